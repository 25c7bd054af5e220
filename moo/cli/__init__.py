"""The ``landing-opt`` command line: one module per group of subcommands, each paired
with the study it runs.

========================  ============================================================
module                    runs
========================  ============================================================
:mod:`.simulate`          :mod:`moo.studies.simulate`
:mod:`.solve`             :mod:`moo.studies.solve`
:mod:`.wind`              :mod:`ocp.plots.wind`
:mod:`.runs`              :mod:`moo.studies.runs` (and :mod:`moo.studies.report`)
:mod:`.validate`          :mod:`moo.studies.validate`
:mod:`.benchmark`         :mod:`moo.studies.robustness`, :mod:`ocp.examples.abort_landing`
:mod:`.aero`              :mod:`ocp.aero` (:mod:`ocp.aero.database`)
========================  ============================================================

Each module has ``register(subparsers, common)``, adding its subcommands, and one
``cmd_*`` handler per subcommand; :mod:`.common` holds the shared options, JSON printing,
scenario loading and one-line error reports; :mod:`.app` builds the parser from the
modules (``_EXTENSIONS``) and dispatches.

Lazy entry point (the only place in the project where imports are deferred on purpose):
the handlers import their study (and ``ocp``, ``tqdm``) inside the function, and
:func:`.app.main` imports ``ocp.config.ConfigError`` only after parsing; at the top, the
CLI modules import only the standard library and :mod:`.common`.  Importing all the
studies (CasADi, SciPy, pymoo, matplotlib) takes seconds and ``import ocp`` alone a
fraction of that, while ``moo.cli`` imports in milliseconds (``python -X importtime -c
"import moo.cli"``), so ``landing-opt --help`` (or a bad option) answers at once.
"""

from moo.cli.app import build_parser, main

__all__ = ["build_parser", "main"]
