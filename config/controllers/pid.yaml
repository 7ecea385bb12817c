# PID heading autopilot (baseline) for the ESSO 190 000 dwt tanker.
# Loaded by fuzzy_autopilot.pid.load_pid(); law and anti-windup in fuzzy_autopilot/pid.py,
# design notes in docs/fuzzy_controller.md.
#   v = kp * e + ki * integral(e dt) + kd * e_dot,  e = wrap(psi_d - psi) [rad], e_dot = r_d - r
#   rudder_command = clip(output_sign * v, -limit, limit)  [rad]
schema_version: 1
name: pid_fossen
type: pid
description: >-
  Fossen-style PID with derivative action on the yaw-rate error and conditional-integration
  anti-windup. Gains by pole placement on a first-order Nomoto model of the tanker in deep
  water, identified from a -5 deg rudder step at 200 m (K = 0.065 1/s, T = 122 s):
  kp = T wn^2 / K, kd = (2 zeta wn T - 1) / K, ki = wn kp / 10 with wn = 0.05 rad/s,
  zeta = 1 (rounded). In shallow water (24 m: K = 0.015 1/s, T = 45 s) the same gains give
  wn = 0.04 rad/s, zeta = 1.0.
design:
  model: first-order Nomoto, r = K * (-delta) / (1 + T s), deep water (200 m)
  K: 0.065          # 1/s
  T: 122.0          # s
  wn: 0.05          # rad/s, closed-loop natural frequency
  zeta: 1.0
units:
  kp: rad/rad
  ki: rad/(rad s)
  kd: rad/(rad/s)
  limit: rad
  integral_limit: rad
gains:
  kp: 4.7           # rad of rudder per rad of heading error
  ki: 0.0235        # rad of rudder per rad*s of integrated heading error (1/s)
  kd: 172.0         # rad of rudder per rad/s of yaw-rate error (s)
limit: 0.6108652382  # rad = 35 deg (the paper's rudder limit)
output_sign: -1      # positive rudder gives negative yaw rate on this tanker
anti_windup: conditional
integral_limit: 0.1745329252   # rad = 10 deg: most rudder the integral term may command
