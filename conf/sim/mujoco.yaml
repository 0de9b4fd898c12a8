# The MuJoCo backend (mujoco-core); every key is documented in docs/backends.md ("MuJoCo").
name: mujoco
# The joint servo: vrep (the authors' V-REP law: v = clip(servo_p * e / dt, +-v_max), at most
# the joint's max effort) or pd (the position servo below). See docs/backends.md.
servo: vrep
servo_p: 0.1
vrep_stiffness: 3.0          # revolute motor gain = this x the joint's effective inertia / dt
vrep_growth_stiffness: 10.0  # prismatic (growth) motor gain, the same way
# servo=pd: revolute position servos (the learner's joints), capped at the joint's 2.5 N m.
revolute_kp: 5.0
revolute_kv: 0.2
revolute_armature: 0.0
# Prismatic (growth) servos, capped at 50 N: stiff, so the legs hold their extension
# under the robot's weight (sag 0.5 mm); the discrete integrator keeps them calm.
prismatic_kp: 20000.0
prismatic_kv: 100.0
prismatic_armature: 0.0
limit_timeconst: 0.01      # joint-limit solref time constant (s): stiffer than MuJoCo's 0.02
integrator: discrete        # euler | implicit | implicitfast | rk4 | discrete
solver_iterations: 100
contact_timeconst: 0.02     # contact solref (MuJoCo's default)
contact_dampratio: 1.0
cone: pyramidal             # pyramidal | elliptic (elliptic is ~2x slower here)
batch_path: rollout         # rollout | batch | python (bitwise identical results)
max_height: 2.0             # root higher than this (m): the physics blew up
