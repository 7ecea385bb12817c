# Mamdani heading autopilot of Pathan, Unar and Memon, "Fuzzy Logic Trajectory Tracking
# Controller for a Tanker", Tables 2-6, with the heading-rate-error typos of Table 4 CORRECTED.
# Schema: docs/fuzzy_controller.md. Loaded by fuzzy_autopilot.fis.paper_controller('corrected').
schema_version: 1
name: paper_corrected
type: mamdani
description: >-
  Pathan, Unar, Memon: 7x7 Mamdani FIS, triangular MFs, min/max, centroid.
  Tables 3, 5, 6 as printed; Table 4 (heading rate error) corrected to its evident
  pattern (breakpoints at multiples of 0.003335 rad/s). Table 2's "-0.4 to -0.4" etc. read
  as the symmetric ranges [-0.4, 0.4], [-0.01, 0.01], [-0.8, 0.8].
source: Pathan D. M., Unar M. A., Memon Z. A., Mehran University Research Journal of
  Engineering and Technology, Tables 2-6; corrections documented in docs/fuzzy_controller.md.
notes: >-
  Units: rad, rad/s, rad (the tables say "deg"; closed-loop evidence for radians in
  docs/fuzzy_controller.md), all gains 1. Corrections against paper_printed.yaml, all in
  heading_rate_error: BN a -0.1333 -> -0.013335 and BP c 0.1333 -> 0.013335 (a misplaced
  decimal point; no effect on any output because inputs are saturated to [-0.01, 0.01] and
  the MFs agree there), and SN b -0.003330 -> -0.003335 (a dropped digit: MN c and ZE a
  print -0.003335 and SP b is +0.003335; this changes outputs by up to about 1e-3 rad and
  makes the controller exactly odd-symmetric, u(-e, -c) = -u(e, c)). Heading error
  BN a / BP c = -+0.530 and rudder BN a / BP c = -+1.0670 are kept as printed (they lie
  outside the ranges, the printed values are symmetric).
units:
  heading_error: rad
  heading_rate_error: rad/s
  rudder: rad
methods:
  and: min
  or: max
  implication: min
  aggregation: max
  defuzzification: centroid      # exact centroid; centroid_discrete (+ points: 101) = MATLAB
inputs:
  - name: heading_error            # psi_d - psi, wrapped
    unit: rad
    range: [-0.4, 0.4]
    terms:                         # Table 3
      - {name: BN, mf: trimf, params: [-0.530, -0.400, -0.266]}
      - {name: MN, mf: trimf, params: [-0.400, -0.266, -0.133]}
      - {name: SN, mf: trimf, params: [-0.266, -0.133, 0.000]}
      - {name: ZE, mf: trimf, params: [-0.133, 0.000, 0.133]}
      - {name: SP, mf: trimf, params: [0.000, 0.133, 0.2660]}
      - {name: MP, mf: trimf, params: [0.133, 0.266, 0.400]}
      - {name: BP, mf: trimf, params: [0.266, 0.400, 0.530]}
  - name: heading_rate_error       # r_d - r
    unit: rad/s
    range: [-0.01, 0.01]
    terms:                         # Table 4, corrected (BN a, SN b, BP c)
      - {name: BN, mf: trimf, params: [-0.013335, -0.010000, -0.006665]}
      - {name: MN, mf: trimf, params: [-0.010000, -0.006665, -0.003335]}
      - {name: SN, mf: trimf, params: [-0.006665, -0.003335, 0.000000]}
      - {name: ZE, mf: trimf, params: [-0.003335, 0.000000, 0.003335]}
      - {name: SP, mf: trimf, params: [0.000000, 0.003335, 0.006665]}
      - {name: MP, mf: trimf, params: [0.003335, 0.006665, 0.010000]}
      - {name: BP, mf: trimf, params: [0.006665, 0.010000, 0.013335]}
outputs:
  - name: rudder                   # raw FIS output; rudder command = output_sign * gain * this
    unit: rad
    range: [-0.8, 0.8]
    terms:                         # Table 5
      - {name: BN, mf: trimf, params: [-1.0670, -0.8000, -0.5333]}
      - {name: MN, mf: trimf, params: [-0.8000, -0.5333, -0.2667]}
      - {name: SN, mf: trimf, params: [-0.5333, -0.2667, 0.0000]}
      - {name: ZE, mf: trimf, params: [-0.2667, 0.0000, 0.2667]}
      - {name: SP, mf: trimf, params: [0.0000, 0.2667, 0.5333]}
      - {name: MP, mf: trimf, params: [0.2667, 0.5333, 0.8000]}
      - {name: BP, mf: trimf, params: [0.5333, 0.8000, 1.0670]}
rules:
  table:                           # Table 6: rows r_error, columns psi_error
    rows: heading_rate_error
    columns: heading_error
    output: rudder
    row_terms: [BN, MN, SN, ZE, SP, MP, BP]
    column_terms: [BN, MN, SN, ZE, SP, MP, BP]
    entries:
      - [BN, BN, MN, MN, SN, SN, ZE]   # r_error BN
      - [BN, MN, MN, SN, SN, ZE, SP]   # r_error MN
      - [MN, MN, SN, SN, ZE, SP, SP]   # r_error SN
      - [MN, SN, SN, ZE, SP, SP, MP]   # r_error ZE
      - [SN, SN, ZE, SP, SP, MP, MP]   # r_error SP
      - [SN, ZE, SP, SP, MP, MP, BP]   # r_error MP
      - [ZE, SP, SP, MP, MP, BP, BP]   # r_error BP
scaling:
  # rudder_command [rad] = output_sign * output_gain * FIS(g_e * e [rad], g_r * e_dot [rad/s])
  input_gains: {heading_error: 1.0, heading_rate_error: 1.0}
  output_gain: 1.0
  output_sign: -1                  # positive rudder turns this tanker to port
