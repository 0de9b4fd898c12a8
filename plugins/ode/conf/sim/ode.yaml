# The ODE backend (ODE 0.16, the system's libode, with V-REP's settings): see docs/backends.md, "ODE".
defaults:
  - /schema/sim/ode@_here_   # every key, its default and range: the schema
  - _self_
