"""6-DoF grasps from a grasp6d export (ONNX Runtime, no torch), of either kind:
- the volumetric net: one depth view with its camera -> the workspace TSDF -> the net's quality,
  orientation and opening volumes -> VGN's selection;
- the grasp scorer: one depth view -> its view volume (cloud, voxel states) -> sampled candidates
  (perception.grasp_candidates) -> the collision check on observed space -> the best `scored` by
  the geometric score scored by the net -> ranked by the chosen rule's probability, those under
  the threshold dropped.
Both give ranked grasps, each a pose (world and camera frames), an opening and a score."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.grasp6d import DecodeConfig, decode, observation_grid


def read_view(path, camera_path=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depth metres with NaN for no reading, K, T_world_camera) from a .npz view (depth, K,
    T_world_camera), or from a .npy / 16-bit .png depth image and a camera JSON file."""
    from perception.grasp_pose import read_camera_file
    from perception.image_io import read_depth, read_npz

    path = Path(path)
    if path.suffix.lower() == ".npz":
        arrays = read_npz(path, "depth view")
        missing = [k for k in ("depth", "K", "T_world_camera") if k not in arrays and not (k != "depth" and camera_path)]
        if missing:
            raise GraspkitError(f"{path}: a depth view needs depth, K and T_world_camera (or --camera); missing {', '.join(missing)}")
        depth = read_depth(arrays["depth"], None, str(path))
        cam = {"K": arrays.get("K"), "T_world_camera": arrays.get("T_world_camera")}
    else:
        if camera_path is None:
            raise GraspkitError(f"{path}: a depth image needs its camera (--camera camera.json with K and T_world_camera)")
        depth = read_depth(path)
        cam = {}
    if camera_path:
        cam.update(read_camera_file(camera_path))
    K, T = cam.get("K"), cam.get("T_world_camera")
    where = camera_path or path
    if K is None or T is None:
        raise GraspkitError(f"{where}: the camera needs K (3x3) and T_world_camera (4x4)")
    try:
        K, T = np.asarray(K, float), np.asarray(T, float)
    except (TypeError, ValueError):
        raise GraspkitError(f"{where}: K and T_world_camera must be numbers") from None
    if K.shape != (3, 3) or T.shape != (4, 4) or not (np.isfinite(K).all() and np.isfinite(T).all()):
        raise GraspkitError(f"{where}: K must be a finite 3x3 and T_world_camera a finite 4x4 matrix")
    if K[0, 0] <= 0 or K[1, 1] <= 0:
        raise GraspkitError(f"{where}: K's focal lengths must be positive")
    return depth, K, T


class Grasp6DPredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, _ = ex.open_export(self.folder, "grasp6d")
        self.resolution = int(self.meta["resolution"])
        self.decode_cfg = DecodeConfig(**self.meta.get("decode", {}))

    def volumes(self, grids) -> dict:
        x = np.stack([np.asarray(g, np.float32) for g in grids])[:, None]
        quality, rotation, width = self.session.run(None, {"grids": x})
        return {"quality": quality, "rotation": rotation, "width": width}

    def raw_outputs(self, inputs) -> dict:
        """The net's volumes for dataset inputs (grids): the contract test's parity check."""
        outs = [self.volumes([g]) for g in inputs]
        return {k: np.concatenate([o[k] for o in outs]) for k in ("quality", "rotation", "width")}

    def plan(self, depth, K, T_world_camera, top_k: int | None = None) -> dict:
        grid = observation_grid(depth, K, T_world_camera, self.resolution)
        if not (grid > 0).any():
            raise GraspkitError("the view shows nothing in the 0.30 m workspace (empty TSDF): check T_world_camera")
        v = self.volumes([grid])
        cfg = self.decode_cfg
        if top_k is not None:
            from dataclasses import replace

            cfg = replace(cfg, max_grasps=int(top_k))
        found = decode(grid, v["quality"][0, 0], v["rotation"][0], v["width"][0, 0], cfg)
        T_camera_world = np.linalg.inv(T_world_camera)
        grasps = []
        for g in found:
            Tw = np.eye(4)
            Tw[:3, :3], Tw[:3, 3] = g["rotation"], g["position"]
            Tc = T_camera_world @ Tw
            grasps.append({"score": round(g["score"], 4), "width_m": round(g["width"], 4), "voxel": g["voxel"],
                           "world": _pose(Tw), "camera": _pose(Tc)})
        return {"grasps": grasps, "best_quality": round(float(v["quality"].max()), 4),
                "_depth": depth, "_K": K, "_T": np.asarray(T_world_camera, float)}

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        options = options or {}
        if kind != "depth":
            raise GraspkitError(f"a grasp6d export takes --depth, not --{kind}")
        depth, K, T = read_view(value, options.get("camera"))
        return self.plan(depth, K, T, options.get("top_k"))

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        if not result["grasps"]:
            return f"no grasp above the quality threshold (best quality {result['best_quality']:.3f})"
        lines = [f"{len(result['grasps'])} grasps, best first (world frame: position m, quaternion xyzw):"]
        for k, g in enumerate(result["grasps"]):
            p, q = g["world"]["position_m"], g["world"]["quaternion_xyzw"]
            lines.append(f"  {k + 1}. score {g['score']:.3f}  at ({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f})  "
                         f"q ({q[0]:+.3f}, {q[1]:+.3f}, {q[2]:+.3f}, {q[3]:+.3f})  opening {g['width_m'] * 100:.1f} cm")
        return "\n".join(lines)

    @staticmethod
    def save(result: dict, out: Path, stem: str) -> list[Path]:
        """The depth view (colour-mapped) with each grasp's fingers and approach drawn, best in green."""
        from perception.draw import draw_grasps_6d

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return [draw_grasps_6d(result["_depth"], result["_K"], result["_T"], result["grasps"], out / f"{stem}_grasps.png")]


class ScorerPlanConfig:
    """The scorer export's planner settings (model.json `planner`; graspkit's task.runner.scorer)."""

    FIELDS = {"rule": "auto", "threshold": 0.5, "scored": 256, "max_grasps": 10, "seed": 0}

    def __init__(self, **kw):
        unknown = sorted(set(kw) - set(self.FIELDS))
        if unknown:
            raise GraspkitError(f"scorer planner: unknown setting(s) {unknown} (known: {', '.join(self.FIELDS)})")
        for k, v in {**self.FIELDS, **kw}.items():
            setattr(self, k, v)
        if self.rule not in ("auto", "vgn", "strict"):
            raise GraspkitError(f"scorer planner: rule must be auto, vgn or strict, not {self.rule!r}")
        self.threshold, self.scored, self.max_grasps = float(self.threshold), int(self.scored), int(self.max_grasps)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.FIELDS}

    def head(self, protocol: str | None = None) -> str:
        """The head that ranks: the rule's, or under `auto` the one of the protocol the grasps are
        judged by (the strict protocol's, else VGN's)."""
        if self.rule != "auto":
            return self.rule
        return "strict" if protocol == "strict" else "vgn"


class ScorerPredictor(Grasp6DPredictor):
    """A grasp scorer export (module docstring)."""

    def __init__(self, export_dir: str | Path):
        from perception.grasp_candidates import CandidateConfig

        self.folder = Path(export_dir)
        self.meta, self.session, _ = ex.open_export(self.folder, "grasp6d")
        self.candidate_cfg = CandidateConfig.from_dict(self.meta.get("candidates"))
        self.plan_cfg = ScorerPlanConfig(**(self.meta.get("planner") or {}))
        self.causes = list(self.meta.get("causes", []))

    def score(self, x: np.ndarray) -> dict:
        out = {"vgn": [], "strict": [], "cause": []}
        for s in range(0, len(x), 512):
            vgn, strict, cause = self.session.run(None, {"candidates": np.asarray(x[s:s + 512], np.float32)})
            out["vgn"].append(vgn), out["strict"].append(strict), out["cause"].append(cause)
        return {k: np.concatenate(v) for k, v in out.items()}

    def raw_outputs(self, inputs) -> dict:
        return self.score(np.stack([np.asarray(x, np.float32) for x in inputs]))

    def plan(self, depth, K, T_world_camera, top_k: int | None = None, rng=None, views=None,
             protocol: str | None = None) -> dict:
        """Ranked grasps from one depth view (`views`: more (depth, K, T) views of the same scene;
        `protocol`: the rule the grasps are judged by, for rule auto)."""
        from perception.grasp_candidates import ViewVolume, plan_inputs, sample, sweep_states

        cfg = self.plan_cfg
        rng = rng if rng is not None else np.random.default_rng(cfg.seed)
        T_world_camera = np.asarray(T_world_camera, float)
        vol = ViewVolume([(depth, K, T_world_camera), *(views or [])], self.candidate_cfg)
        if not len(vol.points):
            raise GraspkitError("the view shows nothing in the 0.30 m workspace above the table: check T_world_camera")
        cand = sample(vol, rng)
        free = np.flatnonzero(~sweep_states(vol, cand.T).collides) if len(cand) else np.zeros(0, int)
        chosen = cand.take(free[np.argsort(-cand.score[free], kind="stable")][: cfg.scored])
        x, _ = plan_inputs(vol, chosen, cfg.seed)
        p = self.score(x) if len(x) else {"vgn": np.zeros(0), "strict": np.zeros(0), "cause": np.zeros((0, len(self.causes)))}
        rule = cfg.head(protocol)
        score = p[rule]
        order = [i for i in np.argsort(-score, kind="stable") if score[i] >= cfg.threshold]
        order = order[: int(top_k if top_k is not None else cfg.max_grasps)]
        T_camera_world = np.linalg.inv(T_world_camera)
        grasps = []
        for i in order:
            Tw = chosen.T[i]
            cause = self.causes[int(np.argmax(p["cause"][i]))] if self.causes else None
            grasps.append({"score": round(float(score[i]), 4), "width_m": round(float(chosen.width[i]), 4),
                           "vgn": round(float(p["vgn"][i]), 4), "strict": round(float(p["strict"][i]), 4),
                           "likeliest_outcome": cause, "world": _pose(Tw), "camera": _pose(T_camera_world @ Tw)})
        return {"grasps": grasps, "rule": rule, "threshold": cfg.threshold, "candidates": int(len(cand)),
                "collision_free": int(len(free)), "scored": int(len(x)),
                "best_quality": round(float(score.max()), 4) if len(score) else 0.0,
                "_depth": depth, "_K": K, "_T": T_world_camera, "_points": chosen.T[:, :3, 3], "_scores": score}

    @staticmethod
    def describe(result: dict) -> str:
        head = (f"{result['candidates']} candidates, {result['collision_free']} clear of observed space, "
                f"{result['scored']} scored ({result['rule']} rule, threshold {result['threshold']:.2f})")
        if not result["grasps"]:
            return f"{head}: no grasp above the threshold (best {result['best_quality']:.3f})"
        return head + "\n" + Grasp6DPredictor.describe(result).split("\n", 1)[1]

    @staticmethod
    def save(result: dict, out: Path, stem: str) -> list[Path]:
        """The depth view in grey, every scored candidate a dot coloured by its score, the grasps drawn."""
        from perception.draw import draw_grasps_6d

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return [draw_grasps_6d(result["_depth"], result["_K"], result["_T"], result["grasps"], out / f"{stem}_grasps.png",
                               candidates=result["_points"], scores=result["_scores"])]


class PartsPredictor(Grasp6DPredictor):
    """A tool part model export (models/tool_parts.py): an observed tool cloud -> per point the
    probabilities of neither, use and handover (perception/tool_parts.py's features). Its `folds`
    are the protocol's fold nets, each with the tools it never saw (`for_tool`: the leave-tools-out net
    for a tool of the training set, this export's net for any other)."""

    def __init__(self, export_dir: str | Path):
        from perception.tool_parts import REGIONS

        self.folder = Path(export_dir)
        self.meta, self.session, _ = ex.open_export(self.folder, "grasp6d")
        if self.meta.get("kind") != "parts":
            raise GraspkitError(f"{self.folder}: not a tool part model export (model.json kind: parts)")
        self.regions_names = list(self.meta.get("regions", REGIONS))
        self.folds = [(self.folder / f["folder"], set(f["held_out"])) for f in self.meta.get("folds", [])]
        self.trained_on = set((self.meta.get("data") or {}).get("tools", []))
        self._fold_predictors: dict = {}

    def for_tool(self, name: str | None) -> tuple["PartsPredictor", str]:
        """(the predictor that never saw tool `name`, which one it is: `fold k` or `export`). A tool the
        export trained on with no fold that held it out is refused: its figure would be on seen data."""
        for k, (folder, held_out) in enumerate(self.folds):
            if name in held_out:
                if k not in self._fold_predictors:
                    self._fold_predictors[k] = PartsPredictor(folder)
                return self._fold_predictors[k], f"fold {k}"
        if name in self.trained_on:
            raise GraspkitError(f"{self.folder}: trained on tool '{name}' and no fold held it out")
        return self, "export"

    def regions(self, points: np.ndarray, normals: np.ndarray, colours: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) region probabilities of one observed cloud (world frame; `colours` RGB in [0, 1], grey if None)."""
        from perception.tool_parts import padded, part_features

        (probs,) = self.session.run(None, {"clouds": padded([part_features(points, normals, colours)])})
        return probs[0]

    def raw_outputs(self, inputs) -> dict:
        """Region probabilities of dataset inputs (features), padded to one length as the datamodule pads them."""
        from perception.tool_parts import padded

        return {"regions": self.session.run(None, {"clouds": padded([np.asarray(x, np.float32) for x in inputs])})[0]}

    def plan(self, depth, K, T_world_camera, top_k: int | None = None, rgb: np.ndarray | None = None) -> dict:
        """The regions of a view's observed cloud (the candidate planners' cloud), coloured from `rgb`."""
        from perception.grasp_candidates import CandidateConfig, checked_views, observed_cloud
        from perception.tool_parts import point_colours

        cfg = CandidateConfig(workspace=0.6)
        views = checked_views([(depth, K, np.asarray(T_world_camera, float))], cfg)
        points, normals = observed_cloud(views, cfg)
        if not len(points):
            raise GraspkitError("the view shows nothing in the workspace above the table: check T_world_camera")
        probs = self.regions(points, normals, point_colours(points, rgb, views[0][1], views[0][2]))
        labels = probs.argmax(1)
        return {"points": int(len(points)), "regions": labels.tolist(),  # per observed point, the likeliest region
                "shares": {r: round(float((labels == k).mean()), 4) for k, r in enumerate(self.regions_names)},
                "colour": rgb is not None, "_points": points, "_probabilities": probs}

    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        """A .npz view (depth, K, T_world_camera, and rgb where it has one) or a depth image with --camera."""
        options = options or {}
        if kind != "depth":
            raise GraspkitError(f"a grasp6d export takes --depth, not --{kind}")
        depth, K, T = read_view(value, options.get("camera"))
        rgb = None
        if str(value).lower().endswith(".npz"):
            with np.load(value) as z:
                rgb = z["rgb"] if "rgb" in z.files else None
        return self.plan(depth, K, T, rgb=rgb)

    @staticmethod
    def describe(result: dict) -> str:
        return f"{result['points']} observed points: " + ", ".join(f"{r} {v:.0%}" for r, v in result["shares"].items()) + \
            ("" if result["colour"] else " (the view has no RGB: colour channels grey)")

    @staticmethod
    def save(result: dict, out: Path, stem: str) -> list[Path]:
        """The observed points from above, coloured by region (use green, handover blue, neither grey)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        colours = np.array([[0.7, 0.7, 0.7], [0.2, 0.7, 0.2], [0.2, 0.4, 0.9]])[np.asarray(result["regions"], int)]
        fig, ax = plt.subplots(figsize=(5, 5))
        ax.scatter(result["_points"][:, 0], result["_points"][:, 1], s=2, c=colours)
        ax.set_aspect("equal")
        ax.set_title(PartsPredictor.describe(result), fontsize=8)
        path = out / f"{stem}_regions.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return [path]


def Predictor(export_dir: str | Path):
    """The predictor of a grasp6d export: the scorer's (model.json kind: scorer), the tool part model's
    (kind: parts) or the volumetric net's."""
    kind = ex.read_meta(Path(export_dir)).get("kind")
    return {"scorer": ScorerPredictor, "parts": PartsPredictor}.get(kind, Grasp6DPredictor)(export_dir)


def _pose(T: np.ndarray) -> dict:
    from perception.grasp_pose import rotation_to_quaternion

    return {"position_m": [round(float(v), 5) for v in T[:3, 3]],
            "quaternion_xyzw": [round(float(v), 5) for v in rotation_to_quaternion(T[:3, :3])]}

