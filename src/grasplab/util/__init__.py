"""grasplab.util: leaf helpers every layer may use (numpy, pandas, joblib, scikit-learn only).

* :mod:`~grasplab.util.arrays` — read-only arrays for frozen records.
* :mod:`~grasplab.util.files` — atomic writes, so a killed run leaves the old file or none.
* :mod:`~grasplab.util.progress` — the one progress-callback protocol.
* :mod:`~grasplab.util.parallel` — ordered maps over processes or threads.
* :mod:`~grasplab.util.tables` — CSV / Parquet tables, chosen by file suffix.
* :mod:`~grasplab.util.validate` — scalar checks that raise the caller's layer error.

Nothing here imports another grasplab layer (only ``grasplab.errors``).
"""

from grasplab.util.arrays import frozen, readonly
from grasplab.util.files import atomic_write, write_json
from grasplab.util.parallel import check_n_jobs, ordered_map, thread_map
from grasplab.util.progress import Progress, stage_progress
from grasplab.util.tables import read_frame, write_frame
from grasplab.util.validate import check_count, check_fraction, check_real

__all__ = [
    "Progress", "atomic_write", "check_count", "check_fraction", "check_n_jobs", "check_real", "frozen",
    "ordered_map", "read_frame", "readonly", "stage_progress", "thread_map", "write_frame", "write_json",
]
