"""Writes notebooks/*.ipynb (outputs stripped) from the cell sources below: one notebook per
task with the paper table, plots and a predict example.  python scripts/make_notebooks.py"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

SETUP = """import json, sys
from pathlib import Path
ROOT = Path.cwd().parent if Path.cwd().name == 'notebooks' else Path.cwd()
sys.path.insert(0, str(ROOT))
from IPython.display import Image, Markdown, display
from graspkit.notebook import job_dirs, paper_sweep, predict"""

NOTEBOOKS = {
    "text": [
        new_markdown_cell("# Text → grasp type\n\nThe paper's table (ours beside the paper's), the confusion matrices, "
                          "the per-object ✓/○/× table (the paper's Tables VII/VIII) and a prediction by object name.\n\n"
                          "Full experiment: `python train.py -m experiment=paper_text hydra.sweep.dir=logs/paper_text`."),
        new_code_cell(SETUP + """
SWEEP = paper_sweep('text', 'logs/paper_text', ['experiment=paper_text', 'task.protocol.n_repeats=1', 'task.protocol.n_splits=3', 'trainer.max_epochs=2'])
display(Markdown((SWEEP / 'summary.md').read_text()))"""),
        new_code_cell("""for job in job_dirs(SWEEP, 'confusion_matrix.png'):
    print(job.name)
    display(Image(filename=str(job / 'confusion_matrix.png'), width=360))"""),
        new_code_cell("display(Markdown((SWEEP / 'per_object.md').read_text()))"),
        new_markdown_cell("## Predict from WordNet\nThe export needs no training data; `--object` picks the graspable sense of the word."),
        new_code_cell("""export = next(SWEEP.glob('*_text_svm_glove/export'))
result = json.loads(predict(export, '--object', 'sponge', '--json').stdout)
print(json.dumps(result, indent=1))"""),
        new_markdown_cell("""## The Python API
`graspkit.load_export` gives the task's predictor (no Lightning, Hydra or training code imported); results are the dicts `predict.py --json` prints. A name can carry a hint, or name its WordNet sense; the other senses come back with their scores."""),
        new_code_cell("""import graspkit
predictor = graspkit.load_export(export)
for r in predictor.predict_batch('object', ['iron', 'iron (golf club)', 'mouse', 'glass']):
    print(f"{r['object']:18s} {r['synset']:14s} {r['grasp']:14s} {r['gloss'][:50]}")
r = predictor.predict_input('object', 'iron', {'sense': 'iron.n.01'})
print(r['synset'], [(a['synset'], a['score']) for a in r['alternatives']])"""),
    ],
    "purpose": [
        new_markdown_cell("# Purpose-based grasp maps on UMD-i\n\nThe paper's Tables II/III analogues and predicted (red) "
                          "vs. true (green) grasp maps.\n\nFull experiment: "
                          "`python train.py -m experiment=paper_purpose hydra.sweep.dir=logs/paper_purpose`."),
        new_code_cell(SETUP + """
SWEEP = paper_sweep('purpose', 'logs/paper_purpose',
                    ['experiment=paper_purpose', 'model=purpose_svm,heatmap_cnn', 'task.protocol.n_rounds=1',
                     'trainer.max_epochs=2', '++model.input_size=96'])
display(Markdown((SWEEP / 'summary.md').read_text()))"""),
        new_code_cell("""import matplotlib.pyplot as plt
import matplotlib.image as mpimg

def overlay_grid(job, n=8, cols=4):
    files = sorted((job / 'overlays').glob('*.png'))[:n]
    rows = (len(files) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis('off')
    for ax, f in zip(axes.ravel(), files):
        ax.imshow(mpimg.imread(f))
        ax.set_title(f.stem, fontsize=7)
    fig.suptitle(job.name)
    fig.tight_layout()
    plt.show()

for job in job_dirs(SWEEP, 'overlays'):
    overlay_grid(job)"""),
        new_markdown_cell("## Predict on one image\n`predict.py` runs an export without the training data."),
        new_code_cell("""import tempfile, zipfile
tmp = Path(tempfile.mkdtemp())
with zipfile.ZipFile(ROOT / 'data/umd_i/UMD_i.zip') as z:
    name = next(n for n in sorted(z.namelist()) if 'hammer' in n and n.endswith('_rgb.jpg'))
    (tmp / 'hammer.jpg').write_bytes(z.read(name))
export = next(SWEEP.glob('*_heatmap_cnn/export'))
result = json.loads(predict(export, '--image', tmp / 'hammer.jpg', '--out', tmp / 'maps', '--json').stdout)
print(json.dumps(result, indent=1)[:1500])
for png in sorted((tmp / 'maps').glob('*.png'))[:2]:
    display(Image(filename=str(png), width=480))"""),
        new_markdown_cell("## Tools from other photos\nThe pretrained heatmap CNN on tool photos that are not UMD's turntable "
                          "shots: Caltech-101's wrench and scissors (other backgrounds, scales and cameras)."),
        new_code_cell("""for photo in ['wrench/image_0001.jpg', 'scissors/image_0002.jpg']:
    out = tmp / Path(photo).parent.name
    result = json.loads(predict(export, '--image', ROOT / 'data/caltech101_subset' / photo, '--out', out, '--json').stdout)
    print(photo, result['purposes'], {k: round(v, 2) for k, v in (result['purpose_scores'] or {}).items()})
    for png in sorted(out.glob('*.png'))[:1]:
        display(Image(filename=str(png), width=480))"""),
    ],
    "scene": [
        new_markdown_cell("# Scene parsing for grasping\n\nBoVW (the paper's) and the crop CNN on the same balanced 70/30 splits, "
                          "their confusion matrices (the paper's Fig. 4), and a real RGB-D table scene parsed into objects "
                          "with grasp parameters (the paper's Fig. 8).\n\nFull experiment: "
                          "`python train.py -m experiment=paper_scene hydra.sweep.dir=logs/paper_scene`."),
        new_code_cell(SETUP + """
SWEEP = paper_sweep('scene', 'logs/paper_scene',
                    ['experiment=paper_scene', 'data=caltech_objects', 'model=bovw_svm,crop_cnn', 'task.protocol.n_repeats=1',
                     'trainer.max_epochs=1', 'task.runner.clutter.scenes=2', 'task.runner.clutter.overlays=2',
                     'data.max_side=128', '++model.input_size=64'])
display(Markdown((SWEEP / 'summary.md').read_text()))"""),
        new_code_cell("""for job in job_dirs(SWEEP, 'confusion_matrix.png'):
    print(job.name)
    display(Image(filename=str(job / 'confusion_matrix.png'), width=360))"""),
        new_markdown_cell("## Parse a real table scene\nDepth segmentation, the classifier on each crop, regionprops and the "
                          "planar grasp; with the capture's intrinsics, the gripper pose in the camera frame."),
        new_code_cell("""import tempfile
tmp = Path(tempfile.mkdtemp())
export = next(SWEEP.glob('*_bovw_svm/export'))
objects = json.loads(predict(export, '--image', ROOT / 'data/rgbd_tabletop/red_mug.npz', '--out', tmp, '--json').stdout)
print(json.dumps(objects, indent=1)[:1500])
display(Image(filename=str(next(tmp.glob('*.png'))), width=480))"""),
        new_markdown_cell("## Crops from other photos\nThe pretrained crop CNN (trained on Caltech-101) on the objects of real "
                          "RGB-D table captures it has never seen: mugs and bowls on a textured table."),
        new_code_cell("""export = next(SWEEP.glob('*_crop_cnn/export'))
for capture in ['red_mug', 'blue_mug', 'green_bowl']:
    found = json.loads(predict(export, '--image', ROOT / f'data/rgbd_tabletop/{capture}.npz', '--out', tmp / capture, '--json').stdout)
    print(capture, [(o['label'], round(o['score'], 2)) for o in found])"""),
        new_markdown_cell("""## Cluttered tables
The depth rules as configured (table workspace, touching objects split at depth steps and normal creases, whatever their colours) and the learned segmenter on rendered tables of held-out YCB meshes (calibrated and with held-out sensors and distractors), scored with the UOIS metrics and failure counts; every real `rgbd_tabletop` capture; and open-set rejection of classes the crop classifier never saw.

Full experiment: `python train.py experiment=scene_clutter hydra.run.dir=logs/scene_clutter_v3`."""),
        new_code_cell("""import os
from graspkit.notebook import paper_run
# quick mode: the small sweep above ran the clutter benchmark too
RUN = next(SWEEP.glob('*_bovw_svm')) if os.environ.get('GRASPKIT_NOTEBOOK_QUICK') == '1' else paper_run('scene_clutter', 'logs/scene_clutter_v4',
                ['experiment=scene_clutter', 'model=bovw_svm', 'data=trashnet', 'data.classes=[glass,metal]',
                 'data.max_side=128', 'model.estimator.vocabulary_size=64', 'model.estimator.max_side=128',
                 'task.protocol.n_repeats=1', 'task.runner.open_set.unknown_classes=[plastic]',
                 'task.runner.clutter.scenes=2', 'task.runner.clutter.segmenters=[depth]',
                 'task.runner.clutter.overlays=2', 'export=false'])
EXPORT = RUN / 'export' if (RUN / 'export').is_dir() else next(SWEEP.glob('*_bovw_svm/export'))
display(Markdown((RUN / 'clutter.md').read_text()))
display(Image(filename=str(RUN / 'clutter_overlays.png'), width=720))
display(Image(filename=str(RUN / 'tabletop_overlays.png'), width=900))"""),
        new_code_cell("""# predict on a rendered cluttered table: every object, 'unknown' below the calibrated confidence,
# and the grasps whose fingers would land on a neighbour
import numpy as np
from perception.clutter import load_meshes, mesh_split, render_clutter
meshes = load_meshes(sorted((ROOT / 'data/ycb_meshes').glob('*.ply')))
scene = render_clutter({k: meshes[k] for k in mesh_split(meshes)['test']}, seed=1000)
np.savez(tmp / 'table.npz', rgb=scene.rgb, depth=scene.depth, K=scene.K)
found = json.loads(predict(EXPORT, '--image', tmp / 'table.npz', '--out', tmp, '--json').stdout)
for o in found:
    print(o['id'], o['label'], round(o['score'], 2), o.get('closest_class', ''), 'collides with', o['grasp']['collides_with'])
display(Image(filename=str(tmp / 'table_objects.png'), width=640))"""),
    ],
    "shape3d": [
        new_markdown_cell("# 3D grasp typing\n\nEigenshape classifiers (weighted Euclidean, MLP, SVM) and PointNet on "
                          "rendered multi-view captures of real YCB meshes, seen and unseen objects, and a real RGB-D "
                          "capture's segmented point cloud.\n\nFull experiment: "
                          "`python train.py -m experiment=paper_shape3d hydra.sweep.dir=logs/paper_shape3d_v2`."),
        new_code_cell(SETUP + """
OBJECTS = '[025_mug,002_master_chef_can,006_mustard_bottle,005_tomato_soup_can,013_apple,056_tennis_ball,030_fork,031_spoon]'
SWEEP = paper_sweep('shape3d', 'logs/paper_shape3d_v2',
                    ['experiment=paper_shape3d', 'data.capture.sweep_deg=90', f'data.objects={OBJECTS}',
                     'task.runner.unseen.n_splits=2', 'task.runner.seen.n_repeats=1', 'trainer.max_epochs=10',
                     'data.n_points=256'])
display(Markdown((SWEEP / 'summary.md').read_text()))"""),
        new_code_cell("""for job in job_dirs(SWEEP, 'metrics.json'):
    m = json.loads((job / 'metrics.json').read_text())
    print(f"{job.name:28s} seen {m['eval/acc_seen_mean']:.3f}  unseen {m['eval/acc_unseen_mean']:.3f}  "
          f"registration {m['registration/rot_err_deg_mean']:.2f} deg / {m['registration/trans_err_mm_mean']:.2f} mm")
for png in sorted(SWEEP.glob('*/confusion_*.png'))[:4]:
    display(Image(filename=str(png), width=320))"""),
        new_markdown_cell("## A real RGB-D capture\nRANSAC table removal and foreground segmentation of a Kinect-style "
                          "capture, the object's cloud rendered to an image, and its predicted grasp type."),
        new_code_cell("""import tempfile
tmp = Path(tempfile.mkdtemp())
export = next(SWEEP.glob('*_pointnet/export'))
result = json.loads(predict(export, '--rgbd', ROOT / 'data/rgbd_tabletop/red_mug.npz', '--out', tmp, '--json').stdout)
print(json.dumps(result, indent=1))
for png in sorted(tmp.glob('*.png')):
    display(Image(filename=str(png), width=420))"""),
    ],
    "grasp2d": [
        new_markdown_cell("# Planar grasps on Cornell\n\nGG-CNN2, a GR-ConvNet-style net and our pretrained-encoder U-Net on "
                          "the same image-wise folds of Cornell folder 01, with the rectangle metric (angle within 30°, "
                          "IoU > 0.25); overlays of hits and misses; a prediction.\n\n"
                          "Full experiment: `python train.py -m experiment=paper_grasp2d hydra.sweep.dir=logs/paper_grasp2d`."),
        new_code_cell(SETUP + """
SWEEP = paper_sweep('grasp2d', 'logs/paper_grasp2d',
                    ['experiment=paper_grasp2d', 'data.max_images=8', 'data.crop=64', 'data.image_height=96',
                     'data.width_norm=32', 'task.protocol.n_splits=2', 'task.runner.overlays=2', 'trainer.max_epochs=1',
                     'logger=none'])
display(Markdown((SWEEP / 'summary.md').read_text()))"""),
        new_markdown_cell("## Hits and misses\nGround truth in green; predicted grasps best first (the top one thickest), "
                          "cyan where the rectangle metric accepts it, red where not; the jaws are the thick sides."),
        new_code_cell("""import matplotlib.image as mpimg
import matplotlib.pyplot as plt

def overlay_grid(job, n=4):
    files = sorted((job / 'overlays').glob('hit_*.png'))[:n] + sorted((job / 'overlays').glob('miss_*.png'))[:n]
    fig, axes = plt.subplots(1, len(files), figsize=(2.6 * len(files), 2.4), squeeze=False)
    for ax, f in zip(axes[0], files):
        ax.imshow(mpimg.imread(f)[30:-30, 50:-50])
        ax.set_title(f.stem, fontsize=7)
        ax.axis('off')
    fig.suptitle(job.name)
    fig.tight_layout()
    plt.show()

for job in job_dirs(SWEEP, 'overlays'):
    overlay_grid(job)"""),
        new_markdown_cell("## Predict on one image\nThe export alone gives the top-k grasps (pixels, angle, opening, "
                          "quality); with `--depth` and `--camera`, each grasp's gripper pose in the robot frame."),
        new_code_cell("""import tempfile
tmp = Path(tempfile.mkdtemp())
export = next(SWEEP.glob('*_grasp_unet/export'))
image = ROOT / 'data/cornell/01/pcd0123r.png'
result = json.loads(predict(export, '--image', image, '--top-k', '3', '--out', tmp, '--json').stdout)
print(json.dumps(result, indent=1))
display(Image(filename=str(tmp / 'pcd0123r_grasps.png'), width=480))"""),
    ],
    "grasp6d": [
        new_markdown_cell("# 6-DoF grasps: a volumetric grasp net on physics labels\n\nVGN's network on the TSDF of one "
                          "depth view, trained on grasps executed in the physics benchmark (VGN's train sets); its "
                          "held-out validation figures and its grasps drawn on a view.\n\nFull run: "
                          "`python train.py experiment=paper_grasp6d` (labels first: `graspkit sim experiment=labels6d`); "
                          "success rates: `python simulate.py -m experiment=sim_vgn planner=logs/paper_grasp6d/export`."),
        new_code_cell(SETUP + """
from graspkit.notebook import paper_run
RUN = paper_run('grasp6d', 'logs/paper_grasp6d',
                ['experiment=paper_grasp6d', 'data.root=data/grasp6d/labels_smoke', 'data.cache_dir=.cache/grasp6d_tests',
                 'task.protocol.test_size=0.34', 'trainer.max_epochs=2', 'logger=none'])
m = json.loads((RUN / 'metrics.json').read_text())
rows = [(k, f"{m[f'eval/{k}']:.3f}") for k in ('accuracy', 'precision', 'recall', 'ap')]
display(Markdown("| held-out scenes: quality at the executed grasps | vgn (ours) |\\n|---|---|\\n"
                 + "\\n".join(f"| {k} | {v} |" for k, v in rows)))"""),
        new_markdown_cell("## Plan on a depth view\nThe export alone: the view's TSDF, the net's volumes, VGN's selection; "
                          "each grasp's pose in the world and camera frames, drawn on the depth image (best in green)."),
        new_code_cell("""import tempfile
tmp = Path(tempfile.mkdtemp())
result = json.loads(predict(RUN / 'export', '--depth', ROOT / 'data/grasp6d/examples/packed_train_0.npz', '--top-k', '5',
                            '--out', tmp, '--json').stdout)
print(json.dumps(result['grasps'][:2], indent=1), '\\nbest quality', result['best_quality'])
display(Image(filename=str(tmp / 'packed_train_0_grasps.png'), width=560))"""),
        new_markdown_cell("## The learned grasp scorer\ngraspkit's 6-DoF planner (`planner=scorer`, the committed export "
                          "`data/grasp6d/scorer_export`): candidates sampled in a cone around each surface normal, those "
                          "whose swept hand crosses observed space dropped, the rest scored by a PointNet from the points in "
                          "the gripper's frame, the unknown space marked. Every scored candidate is a dot from red (0) to "
                          "green (1); the grasps above the threshold are drawn, the best in green. Its physics figures: "
                          "docs/results.md."),
        new_code_cell("""scorer = ROOT / 'data/grasp6d/scorer_export'
result = json.loads(predict(scorer, '--depth', ROOT / 'data/grasp6d/examples/packed_train_0.npz', '--top-k', '3',
                            '--out', tmp, '--json').stdout)
print({k: result[k] for k in ('candidates', 'collision_free', 'scored', 'rule', 'threshold')})
print(json.dumps(result['grasps'][:1], indent=1))
display(Image(filename=str(tmp / 'packed_train_0_grasps.png'), width=560))"""),
    ],
}


def main() -> None:
    folder = Path(__file__).resolve().parent.parent / "notebooks"
    for name, cells in NOTEBOOKS.items():
        for i, cell in enumerate(cells):  # stable ids: regenerating a notebook changes only what changed
            cell["id"] = f"{name.replace('_', '-')}-{i:02d}"
        nb = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}})
        nbformat.write(nb, folder / f"{name}.ipynb")
        print(folder / f"{name}.ipynb")


if __name__ == "__main__":
    main()
