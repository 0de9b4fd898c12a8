"""Every bad input is refused before work starts: exit 2, one line naming the key, no traceback."""
import pytest

from tests.conftest import run_cli

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

CASES = [
    # (override(s), text the one line must contain)
    (["sim=nosuch"], "sim=nosuch"),
    (["morph=nosuch"], "morph=nosuch"),
    (["growth=nosuch"], "growth=nosuch"),
    (["learner=nosuch"], "learner=nosuch"),
    (["evaluator=nosuch"], "evaluator=nosuch"),
    (["generations=0"], "generations=0"),
    (["generations=-1"], "generations=-1"),
    (["generations=abc"], "generations"),
    (["seed=-1"], "seed=-1"),
    (["seed=1.5"], "seed"),
    (["learner.population=0"], "learner.population=0"),
    (["learner.population=1"], "learner.population=1"),
    (["learner.population=ten"], "learner.population"),
    (["growth.until=-5"], "growth.until=-5"),
    (["growth.until=abc"], "growth.until"),
    (["growth=none", "growth.until=20"], "growth.until=20"),
    (["episode.physics_dt=0"], "episode.physics_dt=0"),
    (["episode.physics_dt=-0.005"], "episode.physics_dt=-0.005"),
    (["episode.control_dt=0"], "episode.control_dt=0"),
    (["episode.control_steps=0"], "episode.control_steps=0"),
    (["episode.control_dt=0.0073"], "episode.control_dt=0.0073"),
    (["episode.input_time=minutes"], "episode.input_time=minutes"),
    (["episode.fitness=speed"], "episode.fitness=speed"),
    (["morph.legs=5"], "morph.legs=5"),
    (["morph.legs=0"], "morph.legs=0"),
    (["morph.body_mass=-2"], "morph.body_mass=-2"),
    (["morph.segment_mass=0"], "morph.segment_mass=0"),
    (["morph.segment_length=-0.05"], "morph.segment_length=-0.05"),
    (["morph.stroke=-0.01"], "morph.stroke=-0.01"),
    (["morph.friction=-1"], "morph.friction=-1"),
    (["morph.body_size=[0.3,0.15]"], "morph.body_size"),
    (["morph.body_size=[0.3,-0.15,0.01]"], "morph.body_size"),
    (["morph.joint_range_deg=200"], "morph.joint_range_deg=200"),
    (["morph.name=nosuch"], "morph.name=nosuch"),
    (["evaluator.workers=-1"], "evaluator.workers=-1"),
    (["evaluator=serial", "evaluator.workers=2"], "evaluator.workers=2"),
    (["nosuchkey=1"], "nosuchkey"),
    (["morph.nosuchkey=1"], "nosuchkey"),
    (["resume=/nonexistent/run"], "resume=/nonexistent/run"),
    (["hydra.run.dir=/proc/morphdev-unwritable/run"], "/proc/morphdev-unwritable/run"),
    (["seed="], "seed"),
    (["learner.conn_add_prob=1.5"], "learner.conn_add_prob=1.5"),
    (["learner.node_delete_prob=-0.1"], "learner.node_delete_prob=-0.1"),
    (["learner=multineat", "learner.mutate_add_link_prob=2"], "learner.mutate_add_link_prob=2"),
    (["learner=cmaes", "learner.sigma=0"], "learner.sigma=0"),
    (["sim=pybullet", "sim.nosuchkey=1"], "nosuchkey"),
    (["record.every=0"], "record.every=0"),
    # the fidelity keys: servo law, layout, inertia, fitness, the scenes' numbers
    (["sim.servo=ode"], "sim.servo=ode"),
    (["sim=pybullet", "sim.servo=ode"], "sim.servo=ode"),
    (["sim=dart", "sim.servo=ode"], "sim.servo=ode"),
    (["sim.servo_p=0"], "sim.servo_p=0"),
    (["sim.servo_p=1.5"], "sim.servo_p=1.5"),
    (["sim.vrep_stiffness=0"], "sim.vrep_stiffness=0"),
    (["sim.vrep_growth_stiffness=-1"], "sim.vrep_growth_stiffness=-1"),
    (["sim.limit_timeconst=0"], "sim.limit_timeconst=0"),
    (["morph.layout=spiral"], "morph.layout=spiral"),
    (["morph.inertia=heavy"], "morph.inertia=heavy"),
    (["episode.fitness=head_y"], "episode.fitness=head_y"),
    (["morph.pair_x=[0.1]"], "morph.pair_x"),
    (["morph.head_size=[0.02,0.02]"], "morph.head_size"),
    (["morph.inertia_coxa=[0.001,-0.003,0.005]"], "morph.inertia_coxa"),
    (["morph.max_velocity=0"], "morph.max_velocity=0"),
    (["morph.joint_limit_deg=270"], "morph.joint_limit_deg=270"),
    (["morph.hip_y=-0.086"], "morph.hip_y=-0.086"),
    (["-m", "growth.until=0,60", "--cfg", "job"], "--cfg and --multirun: one at a time"),
]


@pytest.mark.parametrize("overrides,text", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_input_is_one_line(tmp_path, overrides, text):
    out = run_cli(*overrides, cwd=tmp_path, timeout=60)
    assert out.returncode == 2, (out.returncode, out.stdout[-500:], out.stderr[-2000:])
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("morphdev: error: ") and text in lines[0], lines[0]
    assert "Traceback" not in out.stderr
    assert not (tmp_path / "outputs").exists() or not any((tmp_path / "outputs").rglob("history.csv"))
