"""Grasp planners for the physics benchmark (sim/), behind `sim.protocol.Planner`: adapters over
exports (scene, grasp2d, grasp6d) and two trivial baselines.

Every planner here but grasp6d is top-down: it picks a point and a closing direction in the image, and the
grasp approaches straight down (world -z) with the closing direction made horizontal, its depth
set from the cloud under the fingers (`TopDown`). Every planner's grasps then pass one check on
the depth cloud, as a robot's executor would: grasps whose open fingers or palm would land on
something go last (`TopDown.clear`). The hand opens fully for the approach; the planner's
opening is recorded.

- scene export: the scene paper's pipeline (segmentation, region properties, a grasp across
  the major axis at the object's depth); objects whose grasp would land the open fingers on
  another object come last, then the highest objects first.
- grasp2d export (GG-CNN2, GR-ConvNet, grasp_unet): the net's best pixels, through the depth
  and K into 3D; the opening from the width map.
- grasp6d export (the volumetric grasp net): 6-DoF, its grasps as the net ranks them (not top-down).
- grasp6d scorer export (models/grasp_scorer.py): 6-DoF, sampled candidates clear of observed
  space, ranked by the learned scorer's probability under its rule (not top-down).
- highest: the highest point of the cloud in the workspace, a random closing direction.
- random: a random pixel on something above the table, a random closing direction.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit.errors import GraspkitError
from graspkit.root import REPO_ROOT
from sim.types import Grasp, SensorInput
from sim.top_down import TopDown, valid_points

TRIVIAL = ("highest", "random")


class TrivialPlanner:
    """highest: the highest point in the workspace; random: a random point at least `min_height`
    above the table. Both with a random closing direction and the full opening. With more than
    one candidate (`random:8`), the collision check picks among them: a sampling planner with
    a geometric check and nothing learned, between the trivial baselines and the planners."""

    view = "overhead"

    def __init__(self, kind: str, top_down: TopDown | None = None, min_height: float = 0.01, candidates: int = 1):
        if kind not in TRIVIAL:
            raise GraspkitError(f"unknown trivial planner '{kind}' ({', '.join(TRIVIAL)})")
        if candidates < 1:
            raise GraspkitError(f"a {kind} planner needs at least 1 candidate, not {candidates}")
        self.name = kind if candidates == 1 else f"{kind} x{candidates} (collision-checked samples)"
        self.kind = kind
        self.top_down = top_down or TopDown()
        self.min_height = min_height
        self.candidates = candidates

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        """highest: the highest point at `candidates` random closing directions; random:
        `candidates` random (pixel, direction) pairs; the first whose hand clears the cloud
        (else the first)."""
        cloud = valid_points(sensor)
        half = self.top_down.workspace / 2
        ok = (np.abs(cloud[:, 0]) <= half) & (np.abs(cloud[:, 1]) <= half) & (cloud[:, 2] > self.min_height)
        if not ok.any():
            return []
        cand = cloud[ok]
        if self.kind == "highest":
            points = [cand[int(np.argmax(cand[:, 2]))]] * self.candidates
        else:
            points = [cand[int(i)] for i in rng.integers(len(cand), size=self.candidates)]
        grasps = []
        for p in points:
            a = rng.uniform(0, np.pi)
            g = self.top_down.grasp(p, [np.cos(a), np.sin(a), 0.0], self.top_down.max_opening, 1.0, cloud)
            if g is not None:
                grasps.append(g)
        return self.top_down.keep_clear(grasps, cloud)[:1]


def _camera(sensor: SensorInput):
    from perception.grasp_pose import CameraConfig

    return CameraConfig(np.asarray(sensor.K, float), np.asarray(sensor.T_world_camera, float))


class ScenePlanner:
    view = "overhead"

    def __init__(self, export_dir: Path, top_down: TopDown | None = None):
        from graspkit.tasks.scene.predictor import ScenePredictor

        self.predictor = ScenePredictor(export_dir)
        self.name = f"scene ({self.predictor.meta.get('model', 'export')})"
        self.top_down = top_down or TopDown()

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        objects = self.predictor.predict(sensor.rgb, sensor.depth, _camera(sensor))
        cloud = valid_points(sensor)
        ranked = []
        for o in objects:
            g = self.top_down.from_robot_grasp(o["robot_grasp"], o["score"], cloud)
            if g is not None:
                # first: grasps whose fingers land on no other object and whose object fits the
                # opening, then the highest objects first
                blocked = bool(o["grasp"]["collision"]) or o["robot_grasp"]["width_m"] > self.top_down.max_opening
                ranked.append((blocked, -g.T_world_grasp[2, 3], g))
        ranked.sort(key=lambda t: (t[0], t[1]))
        return self.top_down.keep_clear([g for _, _, g in ranked], cloud)


class Grasp2DPlanner:
    view = "overhead"

    def __init__(self, export_dir: Path, top_down: TopDown | None = None, top_k: int = 10):
        from graspkit.tasks.grasp2d.predictor import Grasp2DPredictor

        self.predictor = Grasp2DPredictor(export_dir)
        meta = self.predictor.meta
        data = (meta.get("data") or {}).get("name", "cornell")
        # a net trained on other data than Cornell is another planner: its data names it
        self.name = str(meta.get("model", "grasp2d")) + ("" if data == "cornell" else f" ({data})")
        start = (meta.get("settings") or {}).get("init_from")
        if start:  # fine-tuned from another run (sim pre-training): that run names it too
            self.name += f" (from {Path(str(start).rstrip('/')).name})"
        self.top_down = top_down or TopDown()
        self.top_k = top_k

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        result = self.predictor.predict(sensor.rgb, sensor.depth.astype(np.float32), _camera(sensor), self.top_k)
        cloud = valid_points(sensor)
        grasps = (self.top_down.from_robot_grasp(g["robot_grasp"], g["quality"], cloud) for g in result["grasps"])
        return self.top_down.keep_clear([g for g in grasps if g is not None], cloud)


def world_grasps(grasps: list[dict]) -> list[Grasp]:
    """A 6-DoF predictor's grasps (world pose: position and xyzw quaternion, opening, score) as the benchmark's."""
    from scipy.spatial.transform import Rotation

    out = []
    for g in grasps:
        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(g["world"]["quaternion_xyzw"]).as_matrix()
        T[:3, 3] = g["world"]["position_m"]
        out.append(Grasp(T, g["width_m"], g["score"]))
    return out


class Grasp6DPlanner:
    """A grasp6d export (the volumetric grasp net): its grasps as they are, 6-DoF, best first; no
    top-down projection and no collision check beyond the net's own (VGN's planner)."""

    view = "side"

    def __init__(self, export_dir: Path):
        from graspkit.tasks.grasp6d.predictor import Grasp6DPredictor

        self.predictor = Grasp6DPredictor(export_dir)
        self.name = f"{self.predictor.meta.get('model', 'grasp6d')} net, trained here"  # beside the published VGN row

    def set_decode(self, fields: dict) -> None:
        """Override the export's grasp selection (perception.grasp6d.DecodeConfig fields); the
        planner's name says so, so the table keeps such rows apart."""
        from dataclasses import fields as dc_fields, replace

        known = [f.name for f in dc_fields(self.predictor.decode_cfg)]
        unknown = sorted(set(fields) - set(known))
        if unknown:
            raise GraspkitError(f"decode: unknown setting(s) {unknown} (known: {', '.join(known)})")
        self.predictor.decode_cfg = replace(self.predictor.decode_cfg, **fields)
        self.name += " (" + ", ".join(f"{k} {v}" for k, v in sorted(fields.items())) + ")"

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        try:
            result = self.predictor.plan(sensor.depth, sensor.K, sensor.T_world_camera)
        except GraspkitError:  # nothing in the workspace: no grasp
            return []
        return world_grasps(result["grasps"])


class ScorerPlanner:
    """A grasp scorer export: sample, check against observed space, score, rank (the export's
    ScorerPredictor); `set_decode` overrides its planner settings (rule, threshold, scored, ...).
    Under rule auto it ranks by the head of the job's protocol (`protocol`, set by the job)."""

    view = "side"
    protocol: str | None = None

    def __init__(self, export_dir: Path):
        from graspkit.tasks.grasp6d.predictor import ScorerPredictor

        self.predictor = ScorerPredictor(export_dir)
        cfg = self.predictor.plan_cfg
        self.name = f"grasp scorer ({cfg.rule} rule, threshold {cfg.threshold:g})"

    def set_decode(self, fields: dict) -> None:
        from graspkit.tasks.grasp6d.predictor import ScorerPlanConfig

        self.predictor.plan_cfg = ScorerPlanConfig(**{**self.predictor.plan_cfg.as_dict(), **fields})
        cfg = self.predictor.plan_cfg
        extra = {k: v for k, v in sorted(fields.items()) if k not in ("rule", "threshold")}
        self.name = f"grasp scorer ({cfg.rule} rule, threshold {cfg.threshold:g}" + \
            "".join(f", {k} {v}" for k, v in extra.items()) + ")"

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        try:
            result = self.predictor.plan(sensor.depth, sensor.K, sensor.T_world_camera, rng=rng, protocol=self.protocol)
        except GraspkitError:  # nothing in the workspace: no grasp
            return []
        return world_grasps(result["grasps"])


class FunctionPlanner:
    """A plain function as a planner: `fn(sensor)` or `fn(sensor, rng)` returning grasps best
    first, each a `Grasp` or a 4x4 pose in the world frame (the full opening)."""

    def __init__(self, fn, name: str | None = None, view: str = "side"):
        import inspect

        self.fn = fn
        self.name = name or getattr(fn, "__name__", "planner")
        self.view = view
        try:
            self._with_rng = len(inspect.signature(fn).parameters) >= 2
        except (TypeError, ValueError):
            self._with_rng = True

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        return as_grasps(self.fn(sensor, rng) if self._with_rng else self.fn(sensor), self.name)


def as_grasps(out, name: str = "planner") -> list[Grasp]:
    """A planner's answer as Grasps: a Grasp stays, a 4x4 pose becomes one with the full opening."""
    grasps = []
    for k, g in enumerate(out or []):
        if isinstance(g, Grasp):
            grasps.append(g)
            continue
        T = np.asarray(g, float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise GraspkitError(f"planner '{name}': grasp {k} is neither a Grasp nor a finite 4x4 pose")
        grasps.append(Grasp(T, 0.08, 0.0))
    return grasps


# The one planner registry: a name -> a factory(top_down, argument after ':' or None). Export folders
# resolve by their task (EXPORTS), import paths by importlib; simulate.py's `planners:` keys are
# aliases of any of these. A user's planner needs no entry: an import path or a callable is enough.
PLANNERS: dict = {}
EXPORTS: dict = {}  # (task, kind or None) -> factory(folder, top_down)


def register_planner(name: str, factory) -> None:
    PLANNERS[name] = factory


def _trivial(kind):
    def make(top_down, arg):
        if arg is not None and not arg.isdigit():
            raise GraspkitError(f"planner '{kind}:{arg}': the candidates after ':' must be a whole number")
        return TrivialPlanner(kind, top_down, candidates=int(arg) if arg is not None else 1)
    return make


def _antipodal(top_down, arg):
    from sim.antipodal import AntipodalPlanner

    return AntipodalPlanner()


def _task(labeller, name):
    def make(top_down, arg):
        from sim.tool_planners import TaskPlanner

        if arg is not None:
            raise GraspkitError(f"planner '{name}:{arg}' takes nothing after ':' (its ranking: +decode.rank=sampler)")
        return with_scorer(TaskPlanner(labeller))
    return make


SCORER_EXPORT = REPO_ROOT / "data" / "grasp6d" / "scorer_export"


def with_scorer(planner, folder: Path = SCORER_EXPORT, head: str = "strict"):
    """A task planner whose best-share candidates (the task-agnostic planner's: its best by the sampler's
    score) are ranked by the grasp scorer export's `head` probability (no contact on the approach, lifted:
    the strict rule, learned on VGN objects), its view volume at the scorer's voxel size. Every task
    planner ranks so by default (+decode.rank=sampler: by the sampler's score alone)."""
    from dataclasses import replace

    from graspkit.tasks.grasp6d.predictor import ScorerPredictor
    from perception.grasp_candidates import CandidateConfig, plan_inputs

    predictor = ScorerPredictor(folder)
    base = predictor.candidate_cfg
    planner.cfg = replace(CandidateConfig.from_dict(predictor.meta.get("candidates")), workspace=planner.cfg.workspace,
                          tsdf_resolution=int(round(base.tsdf_resolution * planner.cfg.workspace / base.workspace)))

    def score(vol, cand):
        x, _ = plan_inputs(vol, cand, predictor.plan_cfg.seed)
        return predictor.score(x)[head] if len(x) else np.zeros(0)

    planner.score_candidates = score
    planner.name += " + scorer"
    return planner


register_planner("highest", _trivial("highest"))
register_planner("task_agnostic", _task("agnostic", "task_agnostic"))  # the tool protocol's planners (sim/tool_planners.py)
register_planner("tool_oracle", _task("oracle", "tool_oracle"))
register_planner("tool_geometric", _task("geometric", "tool_geometric"))
register_planner("random", _trivial("random"))
register_planner("antipodal", _antipodal)
EXPORTS[("scene", None)] = ScenePlanner
EXPORTS[("grasp2d", None)] = Grasp2DPlanner
EXPORTS[("grasp6d", None)] = lambda folder, top_down: Grasp6DPlanner(folder)
EXPORTS[("grasp6d", "scorer")] = lambda folder, top_down: ScorerPlanner(folder)
EXPORTS[("grasp6d", "parts")] = lambda folder, top_down: parts_planner(folder)
EXPORTS[("purpose", None)] = lambda folder, top_down: purpose_planner(folder)


def purpose_planner(folder: Path, threshold: float = 0.5, margin: float = 0.15):
    """A purpose-map export (task=purpose, model=heatmap_cnn: seed 000's maps, trained on UMD) as a task
    planner: the RGB view cropped to the tool's observed points (plus `margin` of the box each side; UMD's
    images are close-ups), the `grasp` affordance's map predicted on it, each observed point labelled use
    where the map is at least `threshold` at its pixel and handover elsewhere on the tool."""
    from graspkit.tasks.purpose.predictor import PurposePredictor
    from sim.tool_planners import TaskPlanner

    predictor = PurposePredictor(folder)

    def label_points(vol, sensor, tool):
        if not len(vol.points) or sensor.rgb is None:
            return np.zeros(len(vol.points), int), None
        h, w = sensor.rgb.shape[:2]
        T = np.linalg.inv(np.asarray(sensor.T_world_camera, float))
        p = vol.points @ T[:3, :3].T + T[:3, 3]
        uv = (p @ np.asarray(sensor.K, float).T)[:, :2] / p[:, 2:3]  # each observed point's pixel
        lo, hi = uv.min(0), uv.max(0)
        pad = margin * (hi - lo) + 4
        x0, y0 = np.clip(np.floor(lo - pad), 0, [w - 1, h - 1]).astype(int)
        x1, y1 = np.clip(np.ceil(hi + pad), 1, [w, h]).astype(int)
        grasp = predictor.affordance_map(np.ascontiguousarray(sensor.rgb[y0:y1, x0:x1]), "grasp")
        u = np.clip(np.round(uv[:, 0]).astype(int) - x0, 0, x1 - x0 - 1)
        v = np.clip(np.round(uv[:, 1]).astype(int) - y0, 0, y1 - y0 - 1)
        return np.where(grasp[v, u] >= threshold, 1, 2), "export"

    return with_scorer(TaskPlanner("purpose", label_points=label_points, name="purpose (UMD grasp maps)"))


def parts_planner(folder: Path):
    """A tool part model export (task=tool_parts) as a task planner (sim/tool_planners.py): the sampler's
    candidates ranked by the share of their closing region on the task's predicted region. Each tool is
    labelled by the export's fold net that never saw it (leave-tools-out), any other tool by its final net."""
    from graspkit.tasks.grasp6d.predictor import PartsPredictor
    from sim.tool_planners import TaskPlanner

    predictor = PartsPredictor(folder)

    def label_points(vol, sensor, tool):
        if not len(vol.points):
            return np.zeros(0, int), None
        from perception.tool_parts import point_colours

        net, which = predictor.for_tool(tool)
        colours = point_colours(vol.points, sensor.rgb, sensor.K, sensor.T_world_camera)
        return net.regions(vol.points, vol.normals, colours).argmax(1), which

    return with_scorer(TaskPlanner("parts", label_points=label_points, name="parts (learned part model, tools it never saw)"))


def resolve_planner(spec, top_down: TopDown | None = None, aliases: dict | None = None):
    """Any planner from what a user has: an object with `plan(sensor, rng)`, a function from the
    observation to grasps, a registry name (`highest`, `random:8`, `antipodal`), an alias (simulate.py's
    `planners:` keys), an import path (`my_pkg.my_module:MyPlanner`: a class made with no arguments, an
    instance or a function), or an export folder of a task that plans grasps. Anything else is a one-line error."""
    if not isinstance(spec, (str, Path)):
        if callable(getattr(spec, "plan", None)):
            return check_planner(spec, type(spec).__name__)
        if callable(spec):
            return FunctionPlanner(spec)
        raise GraspkitError(f"planner {spec!r} is neither a planner (an object with plan(sensor, rng)) nor a function")
    spec = str(spec)
    aliases = aliases or {}
    if spec in aliases:
        target = str(aliases[spec])
        if "/" in target and not Path(target).exists():  # an alias of an export that is not built yet
            raise GraspkitError(f"planner '{spec}' is the export {target}, which does not exist yet: train it first "
                                "(its command is beside it under planners: in conf/simulate.yaml)")
        return resolve_planner(target, top_down)
    name, sep, arg = spec.partition(":")
    if name in PLANNERS:
        return PLANNERS[name](top_down, arg if sep else None)
    if sep and "/" not in spec:
        return import_planner(spec)
    folder = Path(spec)
    from graspkit import export as ex

    if not folder.exists():
        known = ", ".join([*PLANNERS, *aliases])
        raise GraspkitError(f"unknown planner '{spec}': not a registered name ({known}), an import path "
                            "(package.module:Planner) or an export folder")
    meta = ex.read_meta(folder)
    task, kind = meta.get("task"), meta.get("kind")
    factory = EXPORTS.get((task, kind)) or EXPORTS.get((task, None))
    if factory is None:
        raise GraspkitError(f"{folder}: a '{task}' export gives no grasps (planners: "
                            f"{', '.join(sorted({t for t, _ in EXPORTS}))} exports, {', '.join(PLANNERS)})")
    return factory(folder, top_down)


def import_planner(spec: str):
    """`package.module:Name` (or `package.module.Name`): a class made with no arguments, an
    instance or a function (sim.types.Planner). It gets a `name` (the spec) and a `view` (side)
    where it has none."""
    import importlib

    module, sep, attr = spec.partition(":")
    if not sep:
        module, _, attr = spec.rpartition(".")
    try:
        found = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise GraspkitError(f"planner '{spec}': cannot import it ({exc})") from None
    if isinstance(found, type):
        try:
            found = found()
        except TypeError as exc:
            raise GraspkitError(f"planner '{spec}': cannot make it with no arguments ({exc})") from None
    elif not callable(getattr(found, "plan", None)) and callable(found):
        return FunctionPlanner(found, name=spec)
    return check_planner(found, spec)


def check_planner(planner, spec: str):
    if not callable(getattr(planner, "plan", None)):
        raise GraspkitError(f"planner '{spec}' has no plan(sensor, rng) method (sim.types.Planner)")
    if not getattr(planner, "name", None):
        planner.name = spec
    if not getattr(planner, "view", None):
        planner.view = "side"
    return planner


def load_planner(spec: str, top_down: TopDown | None = None):
    """A planner from its name, import path or export folder (`resolve_planner`)."""
    return resolve_planner(spec, top_down)
