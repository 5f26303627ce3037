"""Whole archives: every technique group under a folder, one group at a time per worker.

A run finds the group folders (reading nothing), sends one task per group to an executor (this
process, a pool of worker processes, or a dask.distributed cluster), and handles each outcome as
it arrives: the group's templates and its record are written, its part of the report is spooled
to disk, and the group's data is gone before the next. Memory therefore follows the largest
group, not the archive, and a later ``--resume`` keeps every group whose record still matches.

- ``engine_adapter``: the only caller of the engine (average one group; the report's frame).
- ``group_task``: what a worker does for one group; runs wherever the executor puts it.
- ``fingerprint`` and ``record``: a group's inputs and settings, and the record beside its templates.
- ``report_parts``: the per-group parts spooled to disk, Table 1 and the report assembled from them.
- ``executors`` and ``dask_executor``: serial, process pool and dask.distributed.
- ``runner``: one run over an archive, lines in group order, resume.
"""
