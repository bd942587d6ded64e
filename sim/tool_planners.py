"""Task-oriented 6-DoF planners for the tool protocol (protocol=tools): the candidate sampler of
perception/grasp_candidates.py (antipodal geometry, the Panda hand's sweep checked against the
observed space), each candidate's closing region read against a region label per observed point:

- `agnostic`: no labels; the sampler's best grasp, whatever the task (the floor);
- `oracle`: the ground-truth regions (the tool's 2000 labelled points, posed by the simulator)
  projected onto the observed points; what the hand can do when the part is known (the ceiling);
- `geometric`: a stated rule, nothing learned: along the observed tool's long axis, the thinner
  end is the handle, where a person holds a tool to use it (use); the thicker end is handover.

A candidate's task share is the fraction of its closing-region points labelled with the task's
region; candidates rank by share (in 5 % steps), then, among the best share's, by a success
probability where the planner has one (`score_candidates`: the grasp scorer export, by default for
every registered task planner), else by the sampler's geometric score.
"""

from __future__ import annotations

import numpy as np

from perception.errors import GraspkitError
from sim.types import Grasp, SensorInput

LABELLERS = ("agnostic", "oracle", "geometric")
TASK_REGION = {"use": 1, "handover": 2}


def closing_points(vol, cand, margin: float = 0.0) -> list[np.ndarray]:
    """Per candidate, the indices of the observed points between its fingers (the closing region:
    the finger band across, the fingers' length along the approach, the opening along x), the band
    and the length widened by `margin` each side."""
    from perception.grasp_candidates import FINGER_Z

    cfg = vol.cfg
    reach = float(np.hypot(cfg.max_opening / 2, FINGER_Z[1] - FINGER_Z[0])) + 0.01 + 2 * margin
    out = []
    for T, width in zip(cand.T, cand.width):
        idx = np.asarray(vol.tree.query_ball_point(T[:3, 3], reach), int)
        if not len(idx):
            out.append(idx)
            continue
        q = (vol.points[idx] - T[:3, 3]) @ T[:3, :3]
        inside = (np.abs(q[:, 1]) <= cfg.band / 2 + margin) & (q[:, 2] >= FINGER_Z[0] - margin) & \
            (q[:, 2] <= FINGER_Z[1] + margin) & (np.abs(q[:, 0]) <= width / 2)
        out.append(idx[inside])
    return out


def geometric_labels(points: np.ndarray, end_share: float = 0.35) -> np.ndarray:
    """The rule's region per observed point: the long axis of the points (PCA in the table plane), its
    two ends (`end_share` of the length each); the thinner end (the smaller spread across the axis,
    height included) is labelled use (1), the thicker handover (2), the middle 0."""
    if len(points) < 10:
        return np.zeros(len(points), int)
    xy = points[:, :2] - points[:, :2].mean(0)
    axis = np.linalg.svd(xy, full_matrices=False)[2][0]
    t = xy @ axis
    across = np.stack([xy @ np.array([-axis[1], axis[0]]), points[:, 2]], 1)
    lo, hi = t.min(), t.max()
    ends = [t <= lo + end_share * (hi - lo), t >= hi - end_share * (hi - lo)]
    spread = [np.linalg.norm(np.std(across[e], 0)) if e.sum() >= 3 else np.inf for e in ends]
    thin = int(np.argmin(spread))
    labels = np.zeros(len(points), int)
    labels[ends[thin]] = 1
    labels[ends[1 - thin]] = 2
    return labels


class TaskPlanner:
    """A task-oriented planner (module docstring); `labeller` is agnostic, oracle or geometric, or a
    learned one: `label_points(vol, sensor, tool) -> (labels per observed point, which model)` (the part
    model's export, the purpose maps)."""

    view = "side"

    def __init__(self, labeller: str = "oracle", keep: int = 10, workspace: float = 0.6, within: float = 0.01,
                 label_points=None, name: str | None = None):
        if labeller not in LABELLERS and label_points is None:
            raise GraspkitError(f"unknown task labeller '{labeller}' ({', '.join(LABELLERS)})")
        from perception.grasp_candidates import CandidateConfig

        self.labeller, self.keep, self.within, self.label_points = labeller, int(keep), float(within), label_points
        self.cfg = self.sampler_cfg = CandidateConfig(workspace=workspace, tsdf_resolution=120)  # the scorer sets its own
        self.name = name or {"agnostic": "task-agnostic (any part)", "oracle": "oracle (true regions)",
                             "geometric": "geometric (thin end = handle)"}[labeller]
        self.last_model = None  # the learned labeller's model of the last plan (the attempt record's `labeller_model`)
        self.score_candidates = None  # (vol, cand) -> success probability: ranks the best share's candidates (a scorer export)
        self.scored = 256  # candidates of the best share the scorer ranks, the best by the sampler's score
        self.margin = 0.0  # m: the closing region widened by this each side when its share is counted (set_decode)
        self.prefer = "score"  # among equal shares: the sampler's score, or `centre` (nearest the cloud's centroid)

    def set_decode(self, fields: dict) -> None:
        """Ranking settings (simulate.py +decode.margin=0.01 +decode.prefer=centre +decode.rank=sampler); the
        name says so. rank sampler: the best share's candidates by the sampler's score (or `prefer`), not the scorer."""
        unknown = sorted(set(fields) - {"margin", "prefer", "rank"})
        if unknown:
            raise GraspkitError(f"decode: unknown setting(s) {unknown} (known: margin, prefer, rank)")
        if fields.get("prefer", self.prefer) not in ("score", "centre"):
            raise GraspkitError(f"decode.prefer must be score or centre, not {fields['prefer']!r}")
        if fields.get("rank", "scorer") not in ("scorer", "sampler"):
            raise GraspkitError(f"decode.rank must be scorer or sampler, not {fields['rank']!r}")
        if fields.get("rank") == "sampler":
            self.score_candidates, self.cfg = None, self.sampler_cfg
            self.name = self.name.removesuffix(" + scorer")
        self.margin = float(fields.get("margin", self.margin))
        self.prefer = str(fields.get("prefer", self.prefer))
        self.name += " (" + ", ".join(f"{k} {v}" for k, v in sorted(fields.items())) + ")"

    def labels(self, vol, truth: dict | None, tool: str | None = None, sensor: SensorInput | None = None) -> np.ndarray:
        if self.label_points is not None:
            labels, self.last_model = self.label_points(vol, sensor, tool)
            return labels
        if self.labeller == "geometric":
            return geometric_labels(vol.points)
        if truth is None:
            raise GraspkitError("the oracle planner needs the world's ground truth (protocol=tools passes it)")
        from scipy.spatial import cKDTree

        d, k = cKDTree(np.asarray(truth["points"], float)).query(vol.points)
        return np.where(d <= self.within, np.asarray(truth["regions"])[k], 0)

    def plan(self, sensor: SensorInput, rng, task: str = "use", truth: dict | None = None,
             tool: str | None = None) -> list[Grasp]:
        from perception.grasp_candidates import ViewVolume, sample, sweep_states

        if task not in TASK_REGION:
            raise GraspkitError(f"unknown task '{task}' (tasks: {', '.join(TASK_REGION)})")
        vol = ViewVolume([(sensor.depth, sensor.K, sensor.T_world_camera)], self.cfg)
        cand = sample(vol, rng)
        if not len(cand):
            return []
        cand = cand.take(np.flatnonzero(~sweep_states(vol, cand.T).collides))
        if not len(cand):
            return []
        if self.labeller == "agnostic":
            order = np.argsort(-cand.score, kind="stable")
            if self.score_candidates is not None:
                best = order[: self.scored]
                p = np.asarray(self.score_candidates(vol, cand.take(best)), float)
                order = np.concatenate([best[np.argsort(-p, kind="stable")], order[len(best):]])
        else:
            labels = self.labels(vol, truth, tool, sensor)
            share = np.array([np.mean(labels[i] == TASK_REGION[task]) if len(i) else 0.0
                              for i in closing_points(vol, cand, self.margin)])
            # shares in steps of 5 %; ties: the sampler's score, or the grasp nearest the cloud's centroid
            # (the torque a lift puts on the grasp grows with the centre of mass's lever arm)
            second = -cand.score if self.prefer == "score" else \
                np.linalg.norm(cand.T[:, :2, 3] - vol.points[:, :2].mean(0), axis=1)
            bins = np.round(share * 20)
            order = np.lexsort((second, -bins))
            order = order[share[order] > 0] if (share > 0).any() else order
            if self.score_candidates is not None and len(order):
                best = order[bins[order] == bins[order[0]]][: self.scored]
                p = np.asarray(self.score_candidates(vol, cand.take(best)), float)
                order = np.concatenate([best[np.argsort(-p, kind="stable")], order[len(best):]])
        return [Grasp(cand.T[i], float(cand.width[i]), float(cand.score[i])) for i in order[:self.keep]]
