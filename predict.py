"""Predict with an exported model (logs/.../export), without the training code's data.

    text:   python predict.py EXPORT_DIR --text "a small hand tool with a blade" [--json]
            python predict.py EXPORT_DIR --object stapler [--json]
    scene:  python predict.py EXPORT_DIR --image scene.jpg [--out DIR] [--camera camera.json] [--json]
            python predict.py EXPORT_DIR --image capture.npz ...   (RGB-D: rgb, depth, K)
    purpose maps (affordance): python predict.py EXPORT_DIR --image tool.jpg [--out DIR] [--json]
    3D grasp type: python predict.py EXPORT_DIR --mesh obj.ply | --rgbd capture.npz | --points cloud.ply [--out DIR] [--json]

A camera file is JSON: {"K": 3x3, "T_base_camera": 4x4, "table_depth": metres (optional)}.
With an RGB-D capture and no camera file, poses are in the camera frame (T = identity).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graspkit.errors import GraspkitError, OneLineArgumentParser, run_cli


def parse_args(argv=None):
    p = OneLineArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("export_dir", help="an export folder written by train.py (…/export)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--text", help="text task: a description of the object")
    src.add_argument("--object", help="text task: an object name, described from WordNet (offline)")
    src.add_argument("--image", help="scene / affordance task: an RGB image file (scene: or an RGB-D capture .npz)")
    src.add_argument("--mesh", help="shape3d task: a mesh to capture (rendered views) and classify")
    src.add_argument("--rgbd", help="shape3d task: a real single-view capture .npz (rgb, depth, K)")
    src.add_argument("--points", help="shape3d task: an object point cloud (.ply/.pcd/.xyz), z up")
    p.add_argument("--camera", help="scene task: camera JSON (K, T_base_camera, table_depth) for robot-frame poses")
    p.add_argument("--out", help="write pictures (and maps) into this folder")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p.parse_args(argv)


def print_probabilities(probabilities: dict) -> None:
    width = max(len(n) for n in probabilities) + 1
    for name, p in sorted(probabilities.items(), key=lambda kv: -kv[1]):
        print(f"  {name:<{width}} {p:.3f}")


INPUT_TASK = {"text": ("text",), "object": ("text",), "image": ("scene", "affordance"),
              "mesh": ("shape3d",), "rgbd": ("shape3d",), "points": ("shape3d",)}


def main(argv=None):
    args = parse_args(argv)
    from graspkit.export import read_meta

    meta = read_meta(args.export_dir)
    given = next(k for k in INPUT_TASK if getattr(args, k) is not None)
    if meta["task"] not in INPUT_TASK[given]:
        raise GraspkitError(f"{args.export_dir} is a '{meta['task']}' export; --{given} needs a "
                            f"{' or '.join(repr(t) for t in INPUT_TASK[given])} export")
    if meta["task"] == "text":
        return predict_text(args)
    if meta["task"] == "affordance":
        return predict_affordance(args)
    if meta["task"] == "shape3d":
        return predict_shape3d(args)
    return predict_scene(args)


def predict_shape3d(args) -> dict:
    from graspkit.tasks.shape3d_predict import Shape3DPredictor, save_cloud_outputs
    from perception.image_io import read_rgbd

    predictor = Shape3DPredictor(args.export_dir)
    if args.mesh:
        source, cloud = args.mesh, predictor.cloud_from_mesh(args.mesh)
    elif args.rgbd:
        source, cloud = args.rgbd, predictor.cloud_from_rgbd(read_rgbd(args.rgbd))
    else:
        source, cloud = args.points, predictor.cloud_from_file(args.points)
    result = predictor.predict(cloud)
    if args.out:
        save_cloud_outputs(cloud, Path(args.out), Path(source).stem)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"grasp type: {result['grasp_type']}  ({result['points']} object points)")
        print_probabilities(result["probabilities"])
    return result


def predict_affordance(args) -> dict:
    from graspkit.tasks.affordance_predict import AffordancePredictor, write_maps
    from perception.image_io import read_rgb

    predictor = AffordancePredictor(args.export_dir)
    rgb = read_rgb(args.image)
    result = predictor.predict(rgb)
    if args.out:
        write_maps(rgb, result, Path(args.out), Path(args.image).stem, predictor.threshold)
    for g in (result.get("grasp") or {}).values():
        g.pop("_grid")
    if args.json:
        print(json.dumps(result))
    else:
        scores = result["purpose_scores"]
        print("purposes: " + ", ".join(f"{p} ({scores[p]:.2f})" if scores else p for p in result["purposes"]))
        for p, g in (result.get("grasp") or {}).items():
            print(f"  {p:<11} grasp at ({g['x']:.0f}, {g['y']:.0f}) px, {g['cells']} grasp cells")
    return result


def predict_text(args) -> dict:
    from graspkit.tasks.text_predict import TextPredictor

    predictor = TextPredictor(args.export_dir)
    result = {}
    text = args.text
    if args.object is not None:
        from graspkit.object_lookup import lookup_object

        sense = lookup_object(args.object)
        text = sense.text
        result.update(object=args.object, synset=sense.synset, lexname=sense.lexname, gloss=sense.gloss,
                      other_senses=sense.alternatives)
    result.update(predictor.predict(text))
    if args.json:
        print(json.dumps(result, ensure_ascii=False))
    else:
        if "synset" in result:
            print(f"sense: {result['synset']} ({result['lexname']}): {result['gloss']}")
        print(f"grasp: {result['grasp']}")
        print_probabilities(result["probabilities"])
    return result


def predict_scene(args) -> list:
    import numpy as np

    from graspkit.tasks.scene_predict import ScenePredictor, annotate
    from perception.grasp_pose import CameraConfig
    from perception.image_io import read_rgb, read_rgbd

    predictor = ScenePredictor(args.export_dir)
    path = Path(args.image)
    depth, camera_dict = None, None
    if path.suffix.lower() == ".npz":
        capture = read_rgbd(path)
        rgb, depth = capture["rgb"], capture["depth"]
        camera_dict = {"K": capture["K"], "T_base_camera": np.eye(4)}
    else:
        rgb = read_rgb(path)
    if args.camera:
        cam_path = Path(args.camera)
        try:
            loaded = json.loads(cam_path.read_text())
        except FileNotFoundError:
            raise GraspkitError(f"camera file not found: {cam_path}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise GraspkitError(f"camera file {cam_path} is not valid JSON ({exc})") from None
        if not isinstance(loaded, dict):
            raise GraspkitError(f"camera file {cam_path} must hold a JSON object")
        camera_dict = {**(camera_dict or {}), **loaded}
    camera = CameraConfig.from_dict(camera_dict) if camera_dict else None
    objects = predictor.predict(rgb, depth, camera)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        annotate(rgb, objects, out / f"{path.stem}_objects.png")
    result = [{k: v for k, v in o.items() if not k.startswith("_")} for o in objects]
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{len(result)} object(s)")
        for o in result:
            g = o["grasp"]
            print(f"  {o['id']}: {o['label']} ({o['score']:.2f})  area {o['area']}  centroid ({o['centroid'][0]:.1f}, {o['centroid'][1]:.1f})"
                  f"  orientation {o['orientation_deg']:.1f} deg  grasp theta {g['theta_deg']:.1f} deg, width {g['width_px']:.1f} px")
            if "robot_grasp" in o:
                pos = ", ".join(f"{v:.3f}" for v in o["robot_grasp"]["position_m"])
                print(f"     gripper at ({pos}) m, opening {o['robot_grasp']['width_m'] * 1000:.0f} mm")
    return result


if __name__ == "__main__":
    run_cli(main)
