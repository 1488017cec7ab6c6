#!/usr/bin/env python3
"""No `pub` item that nothing outside its module uses (CODE_STYLE.md, "`pub` only where another
module needs it"; issue 34 §1).

Two halves. The compiler's half: the covered modules keep their files private and re-export
their API from `mod.rs` (as `src/optim/mod.rs` does), and `src/sim/` carries
`#![deny(unreachable_pub)]`, so there every `pub` item is re-exported and everything else is
`pub(crate)`, `pub(super)` or private. This script's half: every name the module makes public (its top-level `pub fn`, `struct`, `enum`,
`trait`, `type`, `const`, `static`, `mod` items and its `pub use` re-exports, in its library files)
occurs in code outside the module: another module of `src/`, `src/main.rs`, `tests/`,
`benches/`, `examples/` or the Python module `python/src/`. Comments and string literals do not
count. Methods and fields are not checked here (their names are too common for a text search).

    python3 scripts/check_unused_pub.py            # the covered modules; exit 1 on an unused name
    python3 scripts/check_unused_pub.py --module task   # one module, covered or not (a report)
"""

import argparse
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from check_fn_length import code_only  # noqa: E402
from check_layers import TEST_ATTR, test_only_files  # noqa: E402

# The modules whose `pub` items are checked: every module of the crate.
COVERED = [
    "sim", "optim", "net", "report", "fs", "one_line", "morph", "task", "train", "experiment",
    "record", "cli", "studio",
]
NOT_YET: list = []

# Names no other code names but that are part of a module's surface all the same: the types of
# public fields and of public methods' arguments and results (a user reaches them through those).
SIGNATURE_TYPES = {
    "morph": {
        "BodyGeometry": "`FingerGeometry::bodies`",
        "FingerBody": "`BodyGeometry::spec`",
        "BodyRole": "`FingerBody::role`",
        "CageWeights": "`Component::weights`",
        "Scalar": "the bound of `finger_sim_params`'s scalar",
    },
    "sim": {
        "ContactForce": "`Rollout::contacts`",
        "Derivatives": "`RecordOptions::derivatives`",
        "HullFace": "`ConvexHull::faces`",
        "HullFeature": "`ConvexHull::feature`",
        "JointMotion": "`JointKind::motion`",
        "Motor": "`Model::motors`",
        "Variable": "`Model::variables`",
        "GroundContact": "`Model::ground_contacts`",
        "CuboidContact": "`Model::cuboid_contacts`",
        "Mixed": "the bound of `JointKind::motion`'s velocity scalar",
        "Motion": "`Transform`'s twist methods, `JointMotion`",
        "Force": "`Transform`'s wrench methods",
        "BenchEpisode": "`benchmarks::flip_episode`'s result",
    },
    "task": {
        "ScenarioDef": "`Scenario::def`",
        "Admission": "`ScenarioDef::admission`",
        "BundledModel": "`Scenario::bundled_model`",
        "LossTerm": "`Scenario::loss_terms`",
        "TaskLossFn": "`ScenarioDef::task_loss`",
        "LossEval": "`TaskLossFn`'s argument",
        "IntegratorSpec": "`Scene::integrator`",
        "GroundScene": "`Scene::ground`",
        "FingerScene": "`Scene::finger`",
        "EndEffector": "`FingerScene::end_effector`",
        "ObjectScene": "`Scene::objects`",
        "CuboidSpec": "`ObjectScene::cuboid`",
        "ShapeSpec": "`CuboidSpec::shape`",
        "ContactPair": "`Scene::contacts`",
        "PointSide": "`ContactPair::points`",
        "Surface": "`ContactPair::with`",
        "ContactSpec": "`ContactPair::params`",
        "VariableScene": "`Scene::variables`",
        "Expr3": "`ObjectScene::translation`",
        "Expr": "`Expr3`'s entries",
        "LinExpr": "`Expr::Linear`",
    },
    "train": {
        "ExperienceBuffer": "`Trainer::buffer`",
        "Experience": "`ExperienceBuffer::rows`, `Checkpoint::buffer`",
        "Checkpoint": "`load_checkpoint`'s result",
        "ScaleOptions": "`TrainOptions::scale`",
        "ObjectiveOptions": "`TrainOptions::objective`",
        "LoggedResult": "`read_training_log`'s result",
        "CHECKPOINT_FORMAT": "`Checkpoint::format`'s value",
        "CHECKPOINT_VERSION": "`Checkpoint::version`'s value",
    },
    "experiment": {
        "CEILING_FORMAT": "`CeilingResults::format`'s value",
        "CeilingRow": "`CeilingResults::rows`",
        "StartSpread": "`CeilingSummary::spread_at_best`",
        "ControlStartsRun": "`MethodRun::control_starts`",
        "RESULTS_FORMAT": "`ExperimentResults::format`'s value",
        "MethodSummary": "`Summary::methods`",
        "PairSummary": "`Summary::pairs`",
        "Interval": "`PairSummary::mean_difference`",
    },
    "record": {
        "LinkVisual": "`RolloutRecord::links`",
        "ObjectBox": "`RolloutRecord::objects`",
    },
    "cli": {
        "BenchArgs": "`Commands::Bench`",
        "CeilingArgs": "`Which::Ceiling`",
        "DesignArgs": "`Commands::Design`",
        "EvalArgs": "`Commands::Eval`",
        "ExperimentArgs": "`Commands::Experiment`",
        "CurvesArgs": "`Which::Curves`",
        "ScatterArgs": "`Which::Scatter`",
        "PaperArgs": "`Which::Paper`",
        "MergeArgs": "`Which::Merge`",
        "MappingArgs": "`Which::Mapping`",
        "ExportArgs": "`Commands::Export`",
        "GenAssetsArgs": "`Commands::GenAssets`",
        "RefitArgs": "`Commands::Refit`",
        "StudioArgs": "`Commands::Studio`",
        "TrainArgs": "`Commands::Train`",
        "RunArgs": "`CurvesArgs::run`",
        "ScheduleArgs": "`CurvesArgs::schedule`",
        "RunSpec": "`Prepared::run`",
        "SceneSpec": "`RunSpec::scene`",
        "RecordedFiles": "`ResultFile::recorded_files`'s result",
    },
    "net": {
        "Layer": "`Mlp::layers`",
        "Activations": "`Mlp::forward`",
        "Prediction": "`MorphNet::forward`",
        "Provenance": "`MorphNet::provenance`",
        "FeatureRecord": "`ModelFile::features`",
        "LayerRecord": "`ModelFile::layers`",
        "MODEL_FORMAT": "`ModelFile::format`'s value",
    },
    "report": {
        "SeriesStyle": "`Series::style`",
        "EpisodeRow": "`EpisodeLog::rows`",
    },
    # the studio's: the types its tests and benches reach through `StudioApp`'s accessors
    # (`src/studio/app/queries.rs`) and the methods and fields of what those return.
    "studio": {
        "StudioError": "`StudioApp::new`'s and the setters' error",
        "Viewport": "`StudioApp::viewport`",
        "ViewportOutput": "`Viewport::ui`",
        "PickScene": "`Viewport::ui`",
        "FrameStats": "`StudioApp::last_frame_stats`",
        "OrbitCamera": "`Viewport::camera`",
        "Projected": "`OrbitCamera::project`",
        "Projector": "`OrbitCamera::projector`",
        "DesignSnapshot": "`StudioApp::snapshot`",
        "Compare": "`StudioApp::compare`",
        "CompareScene": "`StudioApp::compare_scene`",
        "RunSlot": "`Compare::runs`",
        "DemoTour": "`StudioApp::demo`",
        "UpdateTiming": "`StudioApp::timing`",
        "DesignState": "`StudioApp::design_state`",
        "FineTuneSettings": "`StudioApp::settings`, `StudioMemory::fine_tune`",
        "Playback": "`StudioApp::playback`",
        "PredictionSource": "`StudioApp::prediction_source`",
        "ResultOrigin": "`SavedResult::origin`",
        "RunProgress": "`StudioApp::progress`",
        "EpisodePoint": "`RunProgress::points`",
        "SceneView": "`StudioApp::scene_view`",
        "PosedBox": "`SceneView::boxes`",
        "TaskHandle": "`StudioApp::task_handles`",
        "MappingTruth": "`StudioApp::mapping_truth`",
        "TruthKey": "`StudioApp::mapping_key`",
        "TruthEntry": "`StudioApp::mapping_truth_entry`",
        "TruthJob": "`MappingTruth::with_job`",
        "VideoSummary": "`write_rollout_video`'s result",
    },
}

ITEM = re.compile(r"^pub\s+(?:unsafe\s+)?(?:const\s+fn|fn|struct|enum|trait|type|const|static|mod)\s+"
                  r"([A-Za-z_][A-Za-z0-9_]*)")
ROOT = pathlib.Path(__file__).resolve().parent.parent
PUB_USE = re.compile(r"^pub\s+use\s+([^;]*);", re.S | re.M)


def library_text(path: pathlib.Path) -> str:
    """`path`'s code without comments, strings and its inline `#[cfg(test)]` module."""
    lines = code_only(path.read_text(encoding="utf-8")).splitlines()
    for k, line in enumerate(lines[:-1]):
        if TEST_ATTR.match(line) and re.match(r"^\s*mod\s+\w+\s*\{", lines[k + 1]):
            return "\n".join(lines[:k])
    return "\n".join(lines)


def use_names(tree: str) -> list[str]:
    """The names a `pub use` tree binds: each leaf's last segment or its `as` alias."""
    tree = re.sub(r"\s+", " ", tree)
    names = []
    for leaf in re.split(r"[{},]", tree):
        leaf = leaf.strip()
        if not leaf or leaf.endswith("::") or leaf == "*":
            continue
        m = re.search(r"\bas\s+([A-Za-z_]\w*)$", leaf)
        name = m.group(1) if m else leaf.split("::")[-1].strip()
        if name and name not in ("self", "super", "crate") and re.fullmatch(r"[A-Za-z_]\w*", name):
            names.append(name)
    return names


def module_files(src: pathlib.Path, module: str, test_only: set) -> list[pathlib.Path]:
    """The library files of `module` (`src/module.rs` or `src/module/**`), test-only files left out."""
    single = src / f"{module}.rs"
    if single.exists():
        return [single]
    files = []
    for p in sorted((src / module).rglob("*.rs")):
        rel = p.relative_to(src)
        if rel in test_only or any(d / "mod.rs" in test_only for d in rel.parents):
            continue
        files.append(p)
    return files


def public_names(files: list[pathlib.Path]) -> dict[str, str]:
    """Each public name of the files with where it is declared (`file:line`)."""
    names = {}
    for p in files:
        text = library_text(p)
        for k, line in enumerate(text.splitlines(), 1):
            m = ITEM.match(line)
            if m:
                names.setdefault(m.group(1), f"{p.relative_to(ROOT)}:{k}")
        for m in PUB_USE.finditer(text):
            line = text[: m.start()].count("\n") + 1
            for name in use_names(m.group(1)):
                names.setdefault(name, f"{p.relative_to(ROOT)}:{line}")
    return names


def outside_text(root: pathlib.Path, own: set) -> str:
    """The code of every Rust file that can use a module's items, apart from the module's own."""
    chunks = []
    for base in ["src", "tests", "benches", "examples", "python/src"]:
        d = root / base
        if not d.exists():
            continue
        for p in sorted(d.rglob("*.rs")):
            if p.resolve() in own:
                continue
            chunks.append(code_only(p.read_text(encoding="utf-8")))
    return "\n".join(chunks)


def unused(root: pathlib.Path, module: str) -> list[str]:
    """`file:line: name` of each public name of `module` that no code outside it mentions."""
    src = root / "src"
    test_only = {p.relative_to("src") for p in test_only_files(pathlib.Path("src"))}
    files = module_files(src, module, test_only)
    own = {p.resolve() for p in (src / module).rglob("*.rs")} if (src / module).is_dir() else {
        (src / f"{module}.rs").resolve()}
    text = outside_text(root, own)
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))
    return [f"{where}: pub {name} is used nowhere outside `{module}`"
            for name, where in sorted(public_names(files).items(), key=lambda kv: kv[1])
            if name not in words and name not in SIGNATURE_TYPES.get(module, {})]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--module", action="append", help="check this module (default: the covered ones)")
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parent.parent
    modules = args.module or COVERED
    bad = []
    for module in modules:
        bad += unused(root, module)
    for b in bad:
        print(b, file=sys.stderr)
    if bad:
        print(f"check_unused_pub: {len(bad)} pub name(s) used nowhere outside their module",
              file=sys.stderr)
        return 1
    left = [n for n in NOT_YET if n not in modules]
    print(f"check_unused_pub: every pub name of {', '.join(modules)} is used outside its module"
          + (f" (not yet covered: {', '.join(left)})" if left else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
