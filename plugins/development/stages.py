"""What the lifetime developments share: per-joint start and end stages -> a generation's lifetimes."""
from __future__ import annotations

import numpy as np

from morphdev.development import Development, Lifetimes, plan_from_stages, ramp, require_growth_joints


class StagedDevelopment(Development):
    """A development whose individuals' growth joints go from start to end stages [P, G].

    The per-generation schedule's stage s moves every start towards its end,
    ``start + s (end - start)`` (``growth=constant``, stage 0, leaves it as it is). The
    generation's body (what the simulators compile: on MuJoCo the V-REP servo's gains come
    from its start pose) is the morphology's at ``reference``, a stage that depends on the
    generation alone, never on the population: an individual scores the same whoever it is
    evaluated with (a replay of one). Values for history.csv, in the morphology's growth
    quantity: the start, the end and the lifetime change ``|end - start|``, each the mean
    over the joints; history's quantity is the population's median start.
    """

    within_lifetime = True
    #: Also each joint's own start, end and change (``start_<joint>_<quantity>``, ...), for developments
    #: whose joints differ between individuals' legs (``development=evolved_per_joint``).
    per_joint_values = False

    def __init__(self, config, morphology, schedule, episode):
        super().__init__(config, morphology, schedule, episode)
        self.option = getattr(self, "option", type(self).__name__)
        self.joints = [j.name for j in morphology.body(0.0).growth_joints]
        require_growth_joints(morphology, self.option)
        name = morphology.quantity.name
        self._names = (f"start_{name}", f"end_{name}", f"change_{name}")
        self._joint_names = tuple(f"{kind}_{joint}_{name}" for kind in ("start", "end", "change") for joint in self.joints)

    @property
    def values(self) -> tuple[str, ...]:
        return self._names + (self._joint_names if self.per_joint_values else ())

    def staged_lifetimes(self, generation: int, start: np.ndarray, end: np.ndarray,
                         reference: float | None = None) -> Lifetimes:
        """The lifetimes of individuals whose joints go from ``start`` to ``end`` [P, G]
        (stages), on the body at stage ``reference`` (default: the schedule's stage)."""
        stage = self.stage(generation)
        start = np.clip(np.asarray(start, dtype=float), 0.0, 1.0)
        end = np.clip(np.asarray(end, dtype=float), 0.0, 1.0)
        start = start + stage * (end - start)
        body = self.morphology.body(stage if reference is None else float(reference))
        plan = plan_from_stages(self.morphology, body, start, ramp(start, end, self.episode.control_steps))
        quantity = np.vectorize(self.morphology.growth_quantity, otypes=[float])
        q_start, q_end = quantity(start), quantity(end)
        change = np.abs(q_end - q_start)
        values = dict(zip(self._names, (q_start.mean(axis=1), q_end.mean(axis=1), change.mean(axis=1))))
        if self.per_joint_values:
            values.update(zip(self._joint_names, np.concatenate([q_start, q_end, change], axis=1).T))
        return Lifetimes(body=body, stage=stage, quantity_stage=float(np.median(start.mean(axis=1))), growth=plan,
                         values=values)
