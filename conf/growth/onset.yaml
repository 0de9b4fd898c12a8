# Delayed linear growth: stage 0 up to generation `start`, 1 from `until` on, linear between.
name: onset
start: 20
until: 80
