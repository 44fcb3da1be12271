"""Parameter studies: sweeps, sampled designs and calibrations of a model file or a scenario,
run on a ``dask.distributed`` cluster, every case recorded as it finishes (docs/studies.md)."""

from softloco.study.engine import StudyInterrupted
from softloco.study.figures import first_order_indices
from softloco.study.runner import StudyResult, run_study
from softloco.study.spec import Study, StudyError, load_study
from softloco.study.tables import update_document

__all__ = ["Study", "StudyError", "StudyInterrupted", "StudyResult", "first_order_indices",
           "load_study", "run_study", "update_document"]
