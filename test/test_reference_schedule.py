"""Heading-command schedules: semantics, YAML files, errors, the shipped configurations."""
import math
import os

import pytest

from reference_generator.model import ReferenceModel
from reference_generator.schedule import (HeadingSchedule, course_change, load_schedule,
                                          parse_schedule)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, 'config', 'reference')
DEG = math.pi / 180.0


def write(tmp_path, text, name='s.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_command_is_last_entry_at_or_before_t():
    s = HeadingSchedule([(100.0, 0.1), (200.0, 0.2), (300.0, -0.05)], initial_heading=0.7)
    assert s.command(0.0) == 0.7
    assert s.command(99.999) == 0.7
    assert s.command(100.0) == 0.1
    assert s.command(199.9) == 0.1
    assert s.command(200.0) == 0.2
    assert s.command(1e9) == -0.05
    assert s(250.0) == 0.2
    assert len(s) == 3 and s.times == (100.0, 200.0, 300.0) and s.end_time == 300.0


def test_course_change():
    s = course_change(45 * DEG)
    assert s.command(0.0) == pytest.approx(45 * DEG)
    s = HeadingSchedule.course_change(0.5, time=10.0, initial_heading=0.1)
    assert s.command(9.0) == 0.1 and s.command(10.0) == 0.5


def test_yaml_degrees_and_radians(tmp_path):
    path = write(tmp_path, 'commands:\n  - {time: 0.0, heading_deg: 10}\n'
                           '  - {time: 1000.0, heading_rad: 0.5}\n'
                           '  - {time: 2000, heading_deg: -5.5}\n')
    s = load_schedule(path, initial_heading=0.2)
    assert s.entries == [(0.0, pytest.approx(10 * DEG)), (1000.0, 0.5),
                         (2000.0, pytest.approx(-5.5 * DEG))]
    assert s.initial_heading == 0.2


@pytest.mark.parametrize('text, words', [
    ('commands: [{time: 0.0, heading_deg: ten}]', ['commands[0]', 'heading_deg', 'number']),
    ('commands: [{time: "0", heading_deg: 1}]', ['commands[0]', 'time', 'number']),
    ('commands: [{time: 5, heading_deg: 1}, {time: 5, heading_deg: 2}]',
     ['commands[1]', 'increasing']),
    ('commands: [{time: 5, heading_deg: 1}, {time: 4, heading_deg: 2}]',
     ['commands[1]', 'increasing']),
    ('commands: [{time: -1, heading_deg: 1}]', ['commands[0]', '>= 0']),
    ('commands: [{time: 0, heading_deg: .nan}]', ['commands[0]', 'finite']),
    ('commands: [{time: 0}]', ['heading_deg', 'heading_rad']),
    ('commands: [{time: 0, heading_deg: 1, heading_rad: 1}]', ['exactly one']),
    ('commands: [{heading_deg: 1}]', ['missing', 'time']),
    ('commands: [{time: 0, heading: 1}]', ['unknown', 'heading']),
    ('commands: []', ['non-empty']),
    ('commands: 3', ['non-empty']),
    ('comands: [{time: 0, heading_deg: 1}]', ['unknown', 'comands']),
    ('- 1\n- 2\n', ['mapping']),
    ('', ['empty']),
    ('commands: [{time: 0, heading_deg: 1}', ['invalid YAML']),
    ('commands:\n  - time: 0\n   heading_deg: 1\n', ['invalid YAML']),
])
def test_malformed_files_raise_one_line(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as info:
        load_schedule(path)
    message = str(info.value)
    assert '\n' not in message
    assert path in message
    for word in words:
        assert word in message


def test_missing_file(tmp_path):
    path = str(tmp_path / 'nope.yaml')
    with pytest.raises(ValueError, match='nope.yaml') as info:
        load_schedule(path)
    assert '\n' not in str(info.value)


def test_direct_construction_errors():
    with pytest.raises(ValueError, match='at least one'):
        HeadingSchedule([])
    with pytest.raises(ValueError, match='increasing'):
        HeadingSchedule([(1.0, 0.0), (0.5, 0.0)])
    with pytest.raises(ValueError, match='number'):
        HeadingSchedule([(1.0, 'north')])
    with pytest.raises(ValueError, match='pair'):
        HeadingSchedule([(1.0,)])


def test_parse_round_trip():
    s = HeadingSchedule([(0.0, 0.1), (10.0, 0.2)], description='x')
    assert parse_schedule(s.to_dict()) == s


def test_shipped_paper_fig6():
    s = load_schedule(os.path.join(CONFIG, 'paper_fig6.yaml'))
    assert [round(h / DEG, 9) for h in s.headings] == [10.0, 20.0, -5.0]
    assert s.times[0] == 0.0
    gaps = [b - a for a, b in zip(s.times, s.times[1:])]
    # every leg lasts at least the 2 % settling time of the default reference model
    settle = ReferenceModel().settling_time_2pct
    assert all(g >= settle for g in gaps)
    model = ReferenceModel()
    model.reset(0.0)
    times = [float(t) for t in range(0, 6001, 5)]
    psi, _ = model.simulate(s.command, times)
    for t_end, heading in [(2000.0, 10.0), (4000.0, 20.0), (6000.0, -5.0)]:
        k = times.index(t_end)
        assert abs(psi[k] / DEG - heading) < 0.02 * 25.0


def test_shipped_course_change_45():
    s = load_schedule(os.path.join(CONFIG, 'course_change_45.yaml'))
    assert s.entries == [(0.0, pytest.approx(45 * DEG))]
