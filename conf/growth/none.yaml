# The reference ("no development"): full-length legs from generation 0.
name: none
until: 0
