"""The sweep: every params file through its notebook, cached and parallel.

One concept per module, each importing only those above it in this list:

- :mod:`~rlstudy.sweep.hashing`: content digests (params, notebook, the code each algorithm's
  training reaches),
- :mod:`~rlstudy.sweep.cost`: the cost model (a run's rough seconds, fitted to measured runs),
- :mod:`~rlstudy.sweep.plan`: profiles, variants, the runs with their inputs hash, validity,
  selection, up-to-date,
- :mod:`~rlstudy.sweep.jobs`: a run's papermill job and the executor contract,
- :mod:`~rlstudy.sweep.local` and :mod:`~rlstudy.sweep.ray`: the executors (Ray optional,
  imported only by ``--executor ray``),
- :mod:`~rlstudy.sweep.execute`: the books of a sweep (order, derived runs, locks, outcomes),
- :mod:`~rlstudy.sweep.command`: ``python -m rlstudy sweep``.

The sweep knows no agent: it reaches the training side only through the run notebooks.
"""

from rlstudy.sweep.command import add_parser, run_sweep
from rlstudy.sweep.execute import Outcome, Terminated, execute
from rlstudy.sweep.hashing import (
                                   algorithm_modules,
                                   code_digest,
                                   library_digest,
                                   module_digests,
                                   module_file,
                                   notebook_digest,
                                   params_digest,
)
from rlstudy.sweep.jobs import Ended, Executor, PapermillJob, papermill_env, papermill_job
from rlstudy.sweep.local import LocalExecutor
from rlstudy.sweep.plan import BUDGET_FIELDS, Run, load_profile, load_variants, plan

__all__ = ["BUDGET_FIELDS", "load_profile", "load_variants", "plan", "Run", "code_digest",
           "module_file", "module_digests", "library_digest", "notebook_digest",
           "params_digest", "PapermillJob", "papermill_job", "papermill_env", "Ended",
           "Executor", "LocalExecutor", "execute", "Outcome", "Terminated", "run_sweep",
           "add_parser", "algorithm_modules"]
