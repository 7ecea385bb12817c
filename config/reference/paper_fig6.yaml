# Trajectory keeping, Pathan, Unar and Memon, Fig. 6: the series of heading commands
# 10, 20 and -5 deg.
# The paper does not give the switching times. With the default reference model
# (omega_n = 0.003 rad/s, zeta = 1) a step settles to 2 % in 1945 s (the paper: "approximately
# 2000 seconds to reach the steady state"), so a command every 2000 s lets each leg settle
# before the next one starts; run the scenario to 6000 s to see the last leg settle.
# Times: s of sim time (starts at 0). Command before t = 0: the initial heading.
description: "Paper Fig. 6 trajectory keeping: 10, 20, -5 deg every 2000 s"
commands:
  - {time: 0.0, heading_deg: 10.0}
  - {time: 2000.0, heading_deg: 20.0}
  - {time: 4000.0, heading_deg: -5.0}
