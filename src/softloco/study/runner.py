"""``run_study``: a study file's cases run on a cluster, recorded, summarized and plotted."""

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from softloco.study.designs import Case, cases, target_values
from softloco.study.engine import Cluster, run_cases, warm
from softloco.study.optimize import calibrate, evaluations
from softloco.study.records import Store
from softloco.study.spec import Study, load_study


@dataclass
class StudyResult:
    """What :func:`run_study` did: the ``study``, its output folder ``out``, the ``records``
    {case id: record}, the number of cases ``run`` now (the others were on disk), the
    cluster's ``startup_s`` and the ``warmup_s`` (s), the ``figures`` written and, for an
    optimisation, SciPy's ``optimum`` (with ``best_case`` and ``best_values``)."""

    study: Study
    out: Path
    records: dict
    run: int = 0
    startup_s: float = 0.0
    warmup_s: float = 0.0
    figures: list = field(default_factory=list)
    optimum: object = None

    @property
    def summary(self):
        return self.out / "summary.csv"

    def count(self, status):
        return sum(record["status"] == status for record in self.records.values())


def run_study(study, out=None, scheduler=None, workers=None, rerun_failed=False, progress=True,
              cache_dir=None, client=None, figures=True):
    """Run the study ``study`` (a :class:`Study` or a study file's path) into the folder
    ``out`` (default ``out/<name>``): the cases not yet recorded there (and the failed ones
    with ``rerun_failed``) on the cluster at ``scheduler`` (an address), or on the dask
    ``client``, or on a new LocalCluster of ``workers`` processes (one per core by default;
    ``cache_dir`` their ``NUMBA_CACHE_DIR``). ``progress`` shows a bar on stderr;
    ``figures`` writes the summary figures. Returns a :class:`StudyResult`; raises
    :class:`~softloco.study.engine.StudyInterrupted` on Ctrl-C (rerun to resume)."""
    study = load_study(study) if not isinstance(study, Study) else study
    store = Store(study, out or Path("out") / study.name)
    result = StudyResult(study, store.out, store.records)
    planned = cases(study) if study.design != "optimize" else []
    todo = [case for case in planned if not store.finished(case, rerun_failed)]
    total = len(planned) if planned else evaluations(study)
    if planned and not todo:
        store.write_summary()
    else:
        _run(study, store, result, todo, total, progress,
             dict(scheduler=scheduler, workers=workers, cache_dir=cache_dir,
                  client=client), rerun_failed)
    if figures:
        from softloco.study.figures import write_figures

        result.figures = write_figures(study, store)
    return result


def _warm_here(study, todo):
    """Warm up in this process on the first of the cases ``todo`` (the optimisation: the
    middle of the ranges) that runs; its {path: value} and metric names, (None, None) if
    none of the first three runs (they will fail as cases)."""
    candidates = [case.values for case in todo[:3]] or [
        {p.name: p.from_unit(0.5) for p in study.parameters}]
    for values in candidates:
        try:
            return target_values(study, values), warm(study.target, target_values(study, values))
        except Exception:      # noqa: BLE001 (the case itself will be recorded as failed)
            continue
    return None, None


def _run(study, store, result, todo, total, progress, cluster_options, rerun_failed):
    """Warm up here, start the cluster, warm its workers, run the cases (or the
    optimisation)."""
    from tqdm import tqdm

    start = time.perf_counter()
    values, names = _warm_here(study, todo)
    unknown = [name for name in study.collect if names is not None and name not in names]
    if unknown:
        raise study.error("metrics", "collect", unknown[0],
                          f"not a metric of the target; its metrics: {names}")
    client_warmup = time.perf_counter() - start
    done = total - len(todo) if study.design != "optimize" else 0
    with Cluster(**cluster_options) as cluster:
        result.startup_s = cluster.startup_s
        start = time.perf_counter()
        if values is not None:
            cluster.warm(study.target, values)
        result.warmup_s = client_warmup + time.perf_counter() - start
        bar = tqdm(total=total, initial=min(done, total), unit="case", file=sys.stderr,
                   disable=not progress, desc=study.name, dynamic_ncols=True)

        def run_batch(batch: list[Case]):
            result.run += len(batch)
            if batch:
                run_cases(cluster, study, store, batch, bar, total)

        with bar:
            if study.design == "optimize":
                result.optimum = calibrate(study, store, run_batch, rerun_failed)
            else:
                run_batch(todo)
