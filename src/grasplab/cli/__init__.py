"""The ``grasplab`` command: parses arguments, calls the layers, prints results.

Errors of grasplab's own (``GraspLabError``) are shown as one line and exit with status 1;
``--debug`` shows the traceback instead. The layers are imported inside the commands that use
them, so that ``grasplab --help`` answers without loading MuJoCo, scikit-learn and matplotlib.
"""

import sys
from contextlib import contextmanager
from pathlib import Path

import click
import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from grasplab import __version__
from grasplab.errors import DataError, GraspLabError

console = Console(stderr=True)
out_console = Console()


@contextmanager
def _progress():
    """A rich progress bar fed by ``callback(stage, done, total)``."""
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=console, transient=False) as bar:
        tasks = {}

        def callback(stage, done, total):
            if stage not in tasks:
                tasks[stage] = bar.add_task(stage, total=total)
            bar.update(tasks[stage], completed=done, total=total)

        yield callback


def _names(value: str | None) -> list[str] | None:
    """A comma-separated column list; names may hold spaces and parentheses."""
    if value is None:
        return None
    return [v.strip() for v in value.split(",") if v.strip()]


def table_options(f):
    """The options that say which columns of a table mean what (docs/data-format.md)."""
    options = [
        click.option("--features", default="auto", show_default=True,
                     help="Feature columns, comma-separated, or 'auto' (every numeric column that is not id/group/outcome)."),
        click.option("--outcome", default=None, help="Success-rate column (values in [0, 1])."),
        click.option("--trials", "trial_cols", default=None, help="Per-trial 0/1 columns, comma-separated (empty = not run)."),
        click.option("--successes", default=None, help="Successes count column (with --n-trials)."),
        click.option("--n-trials", default=None, help="Trials count column (with --successes)."),
        click.option("--per-trial-rows", default=None, help="0/1 outcome column of a table with one row per trial."),
        click.option("--group", default=None, help="Group column (e.g. object) for leave-one-group-out."),
        click.option("--id", "id_column", default=None, help="Grasp id column (default: grasp_id if present)."),
        click.option("--threshold", default=0.8, show_default=True, type=float, help="Success rate at or above which a grasp is good."),
        click.option("--drop-missing", is_flag=True, help="Drop rows with missing or non-finite values (and report them) instead of failing."),
    ]
    for option in reversed(options):
        f = option(f)
    return f


def _load_table(path, features, outcome, trial_cols, successes, n_trials, per_trial_rows, group, id_column, threshold,
                drop_missing):
    from grasplab.data import load_experience

    table = load_experience(
        path, features=_names(features) if features != "auto" else "auto", outcome=outcome, trials=_names(trial_cols),
        successes=successes, n_trials=n_trials, per_trial_rows=per_trial_rows, group=group, id_column=id_column,
        threshold=threshold, drop_missing=drop_missing,
    )
    for notice in table.notices:
        console.print(f"[cyan]notice:[/cyan] {notice}")
    return table


def gp_options(f):
    """GP and protocol options shared by analyze and fit."""
    options = [
        click.option("--inference", type=click.Choice(["laplace", "ep"]), default="laplace", show_default=True),
        click.option("--likelihood", type=click.Choice(["probit", "logit"]), default="probit", show_default=True),
        click.option("--alpha", default=0.05, show_default=True, type=float, help="t-test significance level."),
        click.option("--welch", is_flag=True, help="Welch's unequal-variance t-test instead of Student's."),
        click.option("--seed", default=0, show_default=True, type=int, help="Seed of every random split."),
        click.option("--workers", default=2, show_default=True, type=int, help="Worker processes (results do not depend on it)."),
    ]
    for option in reversed(options):
        f = option(f)
    return f


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="grasplab")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
def cli(debug):
    """grasplab: learn which robot grasps will hold."""


@cli.command()
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--trials", default=10, show_default=True, type=int, help="Shake trials per grasp.")
@click.option("--scale", default=1.0, show_default=True, type=float, help="Multiply the per-object counts of the paper's Fig. 2.")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="CSV or Parquet file to write.")
def generate(seed, trials, scale, out):
    """Write grasplab's synthetic experience table (docs/data-format.md: a stand-in for real data)."""
    from grasplab.data import PAPER_COUNTS, make_synthetic_experience, write_frame

    counts = {k: max(1, round(v * scale)) for k, v in PAPER_COUNTS.items()}
    df = make_synthetic_experience(counts, seed=seed, trials=trials)
    write_frame(df, out)
    out_console.print(f"wrote {len(df)} grasps to {out}")


def _analysis_settings(repeats, curve_repeats, seed, alpha, welch, inference, likelihood, workers):
    from grasplab.experiments.analysis import AnalysisSettings

    return AnalysisSettings(repeats=repeats, curve_repeats=curve_repeats, seed=seed, alpha=alpha, welch=welch,
                            inference=inference, likelihood=likelihood, n_jobs=workers)


def _print_analysis(result):
    s = result.screen
    t = Table(title="Metric screening (Table 3)")
    for col in ("metric", "p-value", "sig", "direction", "AUC", "TPR@10%"):
        t.add_column(col)
    order = np.argsort(s.p_value)
    for i in order:
        r = s.results[i]
        t.add_row(str(s.names[i]), f"{s.p_value[i]:.3g}", "*" if s.significant[i] else "", str(s.direction[i]),
                  f"{r.roc.auc_mean:.2f}", f"{r.roc.tpr_at_mean[1]:.2f}" if r.roc.tpr_at_mean.size > 1 else "")
    out_console.print(t)
    t = Table(title="GP on metric subsets (Table 4)")
    for col in ("model", "TPR@5%", "TPR@10%", "TPR@15%", "AUC"):
        t.add_column(col)
    for r in result.models + ((result.binomial,) if result.binomial is not None else ()):
        t.add_row(r.name, *[f"{m:.2f} ± {e:.2f}" for m, e in zip(r.roc.tpr_at_mean, r.roc.tpr_at_se)],
                  f"{r.roc.auc_mean:.3f} ± {r.roc.auc_se:.3f}")
    out_console.print(t)
    out_console.print(f"report: {result.out_dir / 'report.html'}")


@cli.command()
@click.argument("data", type=click.Path(exists=True, dir_okay=False))
@table_options
@gp_options
@click.option("--repeats", default=100, show_default=True, type=int, help="Stratified 80/20 splits (paper: 100).")
@click.option("--curve-repeats", default=20, show_default=True, type=int, help="Splits per point of the PCA and learning curves.")
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Folder for the report and tables.")
def analyze(data, features, outcome, trial_cols, successes, n_trials, per_trial_rows, group, id_column, threshold,
            drop_missing, inference, likelihood, alpha, welch, seed, workers, repeats, curve_repeats, out):
    """Screen the metrics, evaluate the GP on metric subsets and write a report (goins-2016 §3.3–3.5)."""
    from grasplab.experiments.analysis import run_analysis

    table = _load_table(data, features, outcome, trial_cols, successes, n_trials, per_trial_rows, group, id_column,
                        threshold, drop_missing)
    settings = _analysis_settings(repeats, curve_repeats, seed, alpha, welch, inference, likelihood, workers)
    with _progress() as bar:
        result = run_analysis(table, settings, out, progress=bar)
    _print_analysis(result)


@cli.command()
@click.argument("data", type=click.Path(exists=True, dir_okay=False))
@table_options
@gp_options
@click.option("--select", type=click.Choice(["significant", "top", "all"]), default="significant", show_default=True)
@click.option("--top-k", default=3, show_default=True, type=int, help="Metrics kept by --select top.")
@click.option("--components", default=None, type=int, help="Principal components kept (default: all).")
@click.option("--fpr", default=0.05, show_default=True, type=float, help="Target false-positive rate of the decision threshold.")
@click.option("--repeats", default=20, show_default=True, type=int, help="Splits that set the decision threshold.")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Model file (JSON).")
def fit(data, features, outcome, trial_cols, successes, n_trials, per_trial_rows, group, id_column, threshold,
        drop_missing, inference, likelihood, alpha, welch, seed, workers, select, top_k, components, fpr, repeats, out):
    """Fit the pipeline on a table and save it with its decision threshold at --fpr."""
    from grasplab.evaluate import operating_threshold_from_holdout, repeated_holdout
    from grasplab.learn.model_io import FittedModel, save_model
    from grasplab.learn.pipeline import PipelineSpec, make_pipeline

    if not 0.0 < fpr < 1.0:
        raise click.BadParameter(f"must lie in (0, 1), got {fpr}", param_hint="--fpr")
    table = _load_table(data, features, outcome, trial_cols, successes, n_trials, per_trial_rows, group, id_column,
                        threshold, drop_missing)
    spec = PipelineSpec(select=select, top_k=top_k, n_components=components, alpha=alpha, welch=welch,
                        inference=inference, likelihood=likelihood)
    with _progress() as bar:
        held = repeated_holdout(make_pipeline(spec), table.X, table.y, name="model", repeats=repeats, seed=seed,
                                n_jobs=workers, progress=lambda d, n: bar("threshold at FPR", d, n))
    cut = operating_threshold_from_holdout(held, fpr)
    pipeline = make_pipeline(spec).fit(table.X, table.y)
    model = FittedModel(pipeline=pipeline, feature_names=table.feature_names, decision_threshold=cut, target_fpr=fpr,
                        label_threshold=table.threshold, training_source=str(data), n_train=table.n_rows)
    save_model(model, out)
    out_console.print(f"cross-validated AUC {held.roc.auc_mean:.3f} ± {held.roc.auc_se:.3f} over {repeats} splits; "
                      f"P(good) threshold for {100 * fpr:g} % FPR: {cut:.3f}")
    out_console.print(f"wrote {out}")


@cli.command()
@click.argument("model_path", metavar="MODEL", type=click.Path(exists=True, dir_okay=False))
@click.argument("data", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Scored table (CSV or Parquet).")
def predict(model_path, data, out):
    """Append P(good), latent mean and variance, and the good/bad decision to a table."""
    from grasplab.data import model_inputs, read_frame, write_frame
    from grasplab.learn.model_io import load_model

    model = load_model(model_path)
    df = read_frame(data)
    X = model_inputs(df, model.feature_names, data)
    prob, mean, var, good = model.predict(X)
    scored = df.copy()
    scored["p_good"] = prob
    scored["latent_mean"] = mean
    scored["latent_var"] = var
    scored["good"] = good
    write_frame(scored, out)
    out_console.print(f"scored {len(df)} rows; {int(good.sum())} called good at P(good) ≥ {model.decision_threshold:.3f} "
                      f"({100 * model.target_fpr:g} % FPR under cross-validation); wrote {out}")


@cli.command()
@click.option("--out", default="out/demo", show_default=True, type=click.Path(file_okay=False))
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--repeats", default=20, show_default=True, type=int)
@click.option("--workers", default=2, show_default=True, type=int)
def demo(out, seed, repeats, workers):
    """The learning half on grasplab's synthetic table: analysis → model → scores.

    The table comes from grasplab's documented synthetic generator (docs/data-format.md); no
    simulator. `make demo` runs the whole study instead: `reproduce goins --quick`.
    """
    from grasplab.data import experience_from_frame, make_synthetic_experience, write_frame
    from grasplab.experiments.analysis import run_analysis

    out = Path(out)
    df = make_synthetic_experience(seed=seed)
    data = write_frame(df, out / "experience.csv")
    table = experience_from_frame(df, source=str(data), group="object")
    settings = _analysis_settings(repeats, max(5, repeats // 2), seed, 0.05, False, "laplace", "probit", workers)
    with _progress() as bar:
        result = run_analysis(table, settings, out / "analysis", progress=bar)
    _print_analysis(result)
    ctx = click.get_current_context()
    ctx.invoke(fit, data=str(data), features="auto", outcome=None, trial_cols=None, successes=None, n_trials=None,
               per_trial_rows=None, group="object", id_column=None, threshold=0.8, drop_missing=False,
               inference="laplace", likelihood="probit", alpha=0.05, welch=False, seed=seed, workers=workers,
               select="significant", top_k=3, components=None, fpr=0.05, repeats=repeats, out=str(out / "model.json"))
    ctx.invoke(predict, model_path=str(out / "model.json"), data=str(data), out=str(out / "scored.csv"))


# ----------------------------------------------------------------------------- simulator


@cli.command()
def objects():
    """List the built-in objects with size and mass."""
    from grasplab.geometry import list_objects

    rows = list_objects()
    t = Table(title="Built-in objects")
    for col in ("name", "size [mm]", "mass [g]", "description"):
        t.add_column(col)
    for r in rows:
        size = " × ".join(f"{1000 * r[f'size_{axis}_m']:.0f}" for axis in "xyz")
        t.add_row(r["name"], size, f"{1000 * r['mass_kg']:.0f}", str(r["description"]))
    out_console.print(t)


def object_options(f):
    options = [
        click.option("--object", "object_name", required=True, help="Built-in object name or a mesh file (OBJ, STL, PLY, GLB)."),
        click.option("--units", type=click.Choice(["mm", "cm", "m"]), default="m", show_default=True, help="Units of a mesh file."),
        click.option("--mass", default=None, type=float, help="Object mass [kg] (mesh files)."),
        click.option("--density", default=None, type=float, help="Object density [kg/m³] (mesh files)."),
        click.option("--up", default="+z", show_default=True, help="Up axis of a mesh file (+z, +y, ...)."),
        click.option("--hand", default="barrett", show_default=True, help="barrett, parallel_jaw, or a hand JSON file."),
    ]
    for option in reversed(options):
        f = option(f)
    return f


def _object_and_hand(object_name, units, mass, density, up, hand):
    from grasplab.geometry import get_object
    from grasplab.hands import get_hand

    kwargs = {}
    if Path(object_name).suffix:
        kwargs = {"units": units, "mass": mass, "density": density, "up": up}
    return get_object(object_name, **kwargs), get_hand(hand)


@cli.command()
@click.argument("grasps_path", metavar="GRASPS", type=click.Path(exists=True, dir_okay=False))
@object_options
@click.option("--protocol", type=click.Choice(["goins", "morales"]), default="goins", show_default=True)
@click.option("--trials", default=None, type=int, help="Trials per grasp (default: the protocol's, 10 for goins).")
@click.option("--workers", default=None, type=int, help="Worker processes (default: all cores).")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--batch-size", default=20, show_default=True, type=int, help="Grasps per result shard.")
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local", show_default=True)
@click.option("--address", default=None, help="Ray cluster address (with --backend ray).")
@click.option("--resume", is_flag=True, help="Continue a killed run in --out without repeating finished trials.")
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Results folder (Parquet shards).")
def simulate(grasps_path, object_name, units, mass, density, up, hand, protocol, trials, workers, seed, batch_size,
             backend, address, resume, out):
    """Run shake trials of every grasp in MuJoCo (docs/protocols.md)."""
    from grasplab.hands import read_grasps
    from grasplab.sim import simulate as run

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    grasps = read_grasps(grasps_path)
    with _progress() as bar:
        summary = run(grasps, hand_model, obj, out, protocol=protocol, trials=trials, seed=seed, workers=workers,
                      resume=resume, batch_size=batch_size, backend=backend, address=address,
                      progress=lambda d, n: bar("trials", d, n))
    rate = summary.trials / summary.seconds if summary.seconds > 0 else float("nan")
    out_console.print(f"{summary.trials} trials ({summary.new_trials} new): success rate {summary.success_rate:.3f}, "
                      f"{summary.infeasible} infeasible, {summary.sim_error} sim errors, "
                      f"{summary.good_grasps}/{summary.grasps} grasps good; {rate:.1f} trials/s")


@cli.command()
@click.argument("grasps_path", metavar="GRASPS", type=click.Path(exists=True, dir_okay=False))
@object_options
@click.option("--robust", is_flag=True, help="Add <metric>_mean/_std columns under pose and friction perturbation.")
@click.option("--seed", default=0, show_default=True, type=int, help="Seed of the perturbations.")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Grasp table with the metric columns (CSV or Parquet).")
def metrics(grasps_path, object_name, units, mass, density, up, hand, robust, seed, out):
    """Close each grasp kinematically and add the twelve metrics of goins-2016 Table 1 (docs/metrics.md)."""
    from grasplab.experiments.grasp_metrics import run_metrics

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    with _progress() as bar:
        summary = run_metrics(grasps_path, hand_model, obj, out, robust=robust, seed=seed,
                              progress=lambda d, n: bar("grasps", d, n))
    out_console.print(str(summary))
    out_console.print(f"wrote {out}")


def _one_grasp(grasps_path, grasp_id):
    from grasplab.hands import read_grasps

    grasps = read_grasps(grasps_path)
    for g in grasps:
        if str(g.id) == str(grasp_id):
            return g
    ids = ", ".join(str(g.id) for g in grasps[:10])
    raise DataError(f"{grasps_path}: no grasp with id {grasp_id!r}; ids include {ids}")


@cli.command()
@click.option("--grasps", "grasps_path", required=True, type=click.Path(exists=True, dir_okay=False))
@click.option("--id", "grasp_id", required=True, help="Grasp id.")
@object_options
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Scene file (MJCF XML).")
def scene(grasps_path, grasp_id, object_name, units, mass, density, up, hand, out):
    """Write a MuJoCo scene of one grasp (open it with python -m mujoco.viewer --mjcf FILE)."""
    from grasplab.sim import write_scene

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    path = write_scene(hand_model, obj, _one_grasp(grasps_path, grasp_id), out)
    out_console.print(f"wrote {path}")


@cli.command()
@click.option("--grasps", "grasps_path", required=True, type=click.Path(exists=True, dir_okay=False))
@click.option("--id", "grasp_id", required=True, help="Grasp id.")
@object_options
@click.option("--width", default=640, show_default=True, type=int)
@click.option("--height", default=480, show_default=True, type=int)
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="PNG file.")
def render(grasps_path, grasp_id, object_name, units, mass, density, up, hand, width, height, out):
    """Render one grasp offscreen to a PNG (EGL or OSMesa; a clear message where neither works)."""
    from grasplab.sim import render_grasp

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    path = render_grasp(hand_model, obj, _one_grasp(grasps_path, grasp_id), out, width=width, height=height)
    out_console.print(f"wrote {path}")


@cli.command()
@object_options
@click.option("--n", "n", required=True, type=int, help="Number of grasps.")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Grasp table to write (CSV or Parquet).")
def sample(object_name, units, mass, density, up, hand, n, seed, out):
    """Sample varied, collision-free grasps of one object (docs/protocols.md, "Grasp sampler")."""
    from grasplab.experiments.sampling import sample_grasps
    from grasplab.hands import write_grasps

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    grasps = sample_grasps(obj, hand_model, n, seed=seed)
    path = write_grasps(grasps, out)
    out_console.print(f"wrote {len(grasps)} grasps of {obj.name} to {path}")


@cli.command()
@click.argument("model_path", metavar="MODEL", type=click.Path(exists=True, dir_okay=False))
@click.argument("grasps_path", metavar="GRASPS", type=click.Path(exists=True, dir_okay=False))
@object_options
@click.option("--target", default=0.8, show_default=True, type=float, help="P(good) at which a search stops.")
@click.option("--method", type=click.Choice(["alg1", "cmaes", "cem"]), default="alg1", show_default=True,
              help="Algorithm 1 of goins-2016, CMA-ES, or the cross-entropy method (docs/search.md).")
@click.option("--budget", default=500, show_default=True, type=int, help="Candidate evaluations per grasp.")
@click.option("--objective", type=click.Choice(["mean", "lcb"]), default="mean", show_default=True,
              help="Maximise P(good), or the lower confidence bound latent mean - k * latent std.")
@click.option("--k", "lcb_k", default=1.0, show_default=True, type=float, help="k of the LCB objective.")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--out", required=True, type=click.Path(file_okay=False),
              help="Folder for improved.csv, paths.csv and report.html.")
def improve(model_path, grasps_path, object_name, units, mass, density, up, hand, target, method, budget, objective,
            lcb_k, seed, out):
    """Move each grasp to a nearby one the model scores higher (goins-2016 Algorithm 1, or better searches)."""
    from grasplab.experiments.improvement import run_improve
    from grasplab.hands import read_grasps
    from grasplab.learn.model_io import load_model
    from grasplab.search import Objective

    obj, hand_model = _object_and_hand(object_name, units, mass, density, up, hand)
    model = load_model(model_path)
    grasps = read_grasps(grasps_path)
    with _progress() as bar:
        results = run_improve(model, grasps, hand_model, obj, out, method=method, target=target, budget=budget,
                              seed=seed, objective=Objective(objective, lcb_k), progress=lambda d, n: bar("grasps", d, n))
    t = Table(title=f"{method}: P(good) before → after")
    for col in ("grasp", "before", "after", "evaluations", "stopped"):
        t.add_column(col)
    for r in results:
        t.add_row(r.seed.id, f"{r.seed_score:.3f}", f"{r.score:.3f}", str(r.evaluations), r.stop_reason)
    out_console.print(t)
    n_up = sum(r.improved for r in results)
    out_console.print(f"{n_up} of {len(results)} grasps scored higher; wrote {Path(out) / 'improved.csv'}, "
                      f"{Path(out) / 'paths.csv'}, {Path(out) / 'report.html'}")


@cli.group()
def reproduce():
    """End-to-end reproductions of the papers in simulation."""


@reproduce.command("goins")
@click.option("--quick", is_flag=True, help="Fewer grasps, trials and repeats (what make demo runs; the report says "
              "what was reduced).")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--grasps", default=None, type=int, help="Total grasps, in Fig. 2's proportions (default 522).")
@click.option("--grasps-file", default=None, type=click.Path(exists=True, dir_okay=False),
              help="Grasp table to run instead of sampling (docs/reproduce.md, \"Importing grasps\").")
@click.option("--units", "grasps_units", default="m", show_default=True, type=click.Choice(["m", "cm", "mm"]),
              help="Length unit of --grasps-file's x, y, z.")
@click.option("--trials", default=None, type=int, help="Shake trials per grasp (default 10).")
@click.option("--repeats", default=None, type=int, help="80/20 splits (default 100).")
@click.option("--curve-repeats", default=None, type=int, help="Splits per point of the PCA and learning curves (default 20).")
@click.option("--workers", default=2, show_default=True, type=int)
@click.option("--resume", is_flag=True, help="Continue a run in --out, skipping finished stages.")
@click.option("--improve/--no-improve", default=True, show_default=True,
              help="Run the Table 5 GP-guided improvement study (32 seeds, budget 500; --quick: 9, 200).")
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Folder of every stage and the report.")
def reproduce_goins_cmd(quick, seed, grasps, grasps_file, grasps_units, trials, repeats, curve_repeats, workers, resume,
                        improve, out):
    """goins-2016 end to end: sample → metrics → shake trials → analysis → improvement → report (OUT/report.html)."""
    from grasplab.experiments.reproduce import reproduce_goins

    with _progress() as bar:
        summary = reproduce_goins(out, quick=quick, seed=seed, grasps=grasps, trials=trials, repeats=repeats,
                                  curve_repeats=curve_repeats, workers=workers, resume=resume, grasps_file=grasps_file,
                                  grasps_units=grasps_units, improve=improve, progress=bar)
    s = summary["sample"]
    out_console.print(f"{s['grasps_in_table']} grasps in the table ({s['excluded_no_trials']} without trials, "
                      f"{s['excluded_nan_metrics']} with missing metrics left out): {s['percent_good']:.1f} % good "
                      f"(paper: 72 %)")
    t = Table(title="Verdicts")
    for col in ("claim", "holds", "evidence"):
        t.add_column(col)
    for v in summary["verdicts"]:
        t.add_row(v["claim"], {True: "yes", False: "no", None: "n/a"}[v["holds"]], v["evidence"])
    out_console.print(t)
    if "improvement_error" in summary:
        out_console.print(f"[yellow]improvement study not run: {summary['improvement_error']}[/yellow]")
    out_console.print(f"timings [s]: {summary['timings']}; load average at start {summary['machine']['load_at_start']}, "
                      f"at the report {summary['machine']['load_at_report']}; report: {Path(out) / 'report.html'}")


def main(argv=None) -> int:
    """Entry point: run the CLI, turning grasplab errors into one message and exit status 1."""
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        rc = cli.main(args=args, prog_name="grasplab", standalone_mode=False)
    except click.exceptions.Abort:
        console.print("aborted")
        return 130
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except GraspLabError as exc:
        if "--debug" in args:
            raise
        console.print(f"[bold red]error:[/bold red] {exc}", highlight=False)
        return 1
    return rc if isinstance(rc, int) else 0


if __name__ == "__main__":
    sys.exit(main())
