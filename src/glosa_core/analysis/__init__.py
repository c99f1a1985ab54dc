"""Deployment-scale analysis of MAP/SPaT/BSM logs on Dask (outside the pure core: I/O).

:mod:`.cli` (``glosa-core analyze``), :mod:`.partition` (the tasks), :mod:`.summary`
(the per-approach counters), :mod:`.corpus` (a synthetic log corpus), :mod:`.plot`.
Needs the ``analyze`` extra (``dask[distributed]``, ``pyarrow``); ``plot`` for ``--plot``.
See ``docs/analysis.md``.
"""
