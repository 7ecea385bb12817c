# Course changing, Pathan, Unar and Memon, Figs. 4-5: one 45 deg heading command at t = 0
# (from the initial heading, normally 0). The default reference model settles to 2 % of the
# step in 1945 s; run the scenario to about 3000 s.
description: "Paper Figs. 4-5 course change: 45 deg at t = 0"
commands:
  - {time: 0.0, heading_deg: 45.0}
