"""Bad input at the edges of a node: its command line and parameters of the wrong type.

Used by the nodes of every package (``tanker_sim``, ``fuzzy_autopilot``,
``reference_generator``), which depend on ``tanker_common`` and not on each other.

* :func:`init_ros` is ``rclpy.init``; a command line that rcl cannot parse (a missing or
  malformed ``--params-file``, a bad ``-p`` rule, an unknown ROS argument) raises ``ValueError``
  with one line instead of rclpy's ``RCLError`` (whose traceback the executables printed), and
  rcl's own ``Failed to parse global arguments`` log line on stderr is held back; anything else
  printed during a successful init is passed on.
* :func:`explain_refusal` is a pre-set-parameters callback: a value of the wrong type (a string
  for a double, 24 for a double, ...) or an unknown parameter name is refused by rclpy with a
  reason that names neither the parameter nor what it accepts (``Wrong parameter type, expected
  'Type.DOUBLE' got 'Type.STRING'``, ``Invalid access to undeclared parameter(s): []``) and
  without a log line; this logs one warning that says both. It changes nothing.
"""
from __future__ import annotations

import os
import re
import sys
import tempfile

import rclpy
from rclpy.parameter import Parameter

__all__ = ['init_ros', 'explain_refusal']

_KIND = {'BOOL': 'a boolean', 'INTEGER': 'an integer', 'DOUBLE': 'a double', 'STRING': 'a string',
         'BYTE_ARRAY': 'a byte array', 'BOOL_ARRAY': 'a boolean array',
         'INTEGER_ARRAY': 'an integer array', 'DOUBLE_ARRAY': 'a double array',
         'STRING_ARRAY': 'a string array', 'NOT_SET': 'unset'}


def init_ros(args=None) -> None:
    """``rclpy.init(args=args)``; ValueError (one line) if rcl cannot parse the command line."""
    sys.stderr.flush()
    saved = os.dup(2)
    failed = None
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(args=args)
        except RuntimeError as err:   # rclpy's RCLError and UnknownROSArgsError
            failed = err
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        if failed is None:
            held.seek(0)
            text = held.read()
            if text:
                os.write(2, text)
            return
    lines = str(failed).strip().splitlines()
    text = re.sub(r',? at /[^,]*', '', lines[0] if lines else type(failed).__name__)
    text = text.replace('failed to initialize rcl: ', '')
    match = re.match(r"Couldn't parse params file: '--params-file (.*)'\. Error: (.*)", text)
    if match:
        raise ValueError(f'cannot read parameter file {match[1]}: {match[2]}')
    if type(failed).__name__ == 'UnknownROSArgsError':
        text = f'unknown ROS arguments {text}'
    raise ValueError(f'bad command line: {text}')


def explain_refusal(node, params):
    """Pre-set-parameters callback of ``node``: log why rclpy will refuse a wrong type or an
    unknown name (parameter, expected type, allowed range, description); returns ``params``."""
    for p in params:
        if not node.has_parameter(p.name):
            names = ', '.join(sorted(node.list_parameters([], 0).names))
            node.get_logger().warning(f'parameter change refused: {node.get_name()} has no '
                                      f'parameter {p.name!r} (it has {names})')
            continue
        d = node.describe_parameter(p.name)
        if d.dynamic_typing or p.type_ == Parameter.Type.NOT_SET or p.type_.value == d.type:
            continue
        expected = Parameter.Type(d.type).name
        allowed = ''
        if d.floating_point_range:
            r = d.floating_point_range[0]
            allowed = f' in [{r.from_value:g}, {r.to_value:g}]'
        elif d.integer_range:
            r = d.integer_range[0]
            allowed = f' in [{r.from_value}, {r.to_value}]'
        hint = (f'; write {float(p.value)!r}' if p.type_ == Parameter.Type.INTEGER
                and expected == 'DOUBLE' else '')
        what = f' ({d.description})' if d.description else ''
        node.get_logger().warning(
            f'parameter change refused: {p.name}{what} must be {_KIND.get(expected, expected)}'
            f'{allowed}, got {p.value!r} ({_KIND.get(p.type_.name, p.type_.name)}{hint})')
    return params
