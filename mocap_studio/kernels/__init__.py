"""numba kernels (``nogil=True, cache=True``, no Python objects inside), one module per kernel
family, each in three layers as stumpy has them: ``@njit`` loops, ``@njit`` kernels that drive
them over whole series, and the validating Python functions that callers import.

The families:
- ``dtw``      DTW (docs/method.md §5, §8) and the numerics every DTW here shares: the
               Sakoe-Chiba band, the local costs, the step patterns (one cell of symmetric2,
               symmetric1 and tslearn's recursion), the lanes (K matrices side by side);
               dtw_distance, dtw_normalized_distance, dtw_distances_to, dtw_path
- ``dba``      DTW barycenter averaging (docs/method.md §5): the medoid, the batched and pruned
               alignment passes, the mean update and bounds, the method's run and tslearn's
               replay; dba, dba_many, medoid_index
- ``kalman``   the local-level model (docs/method.md §4): the exact-diffuse filter, the
               smoother, the analytic score and the BFGS fit that ``core.la`` runs;
               local_level_filter, _smooth, _loglik, _score
- ``pose``     poses (docs/method.md §9, §12, §13): root-relative positions, per-frame 3D
               errors, quaternions to Tait-Bryan tracks, the pose DTW and NA-rot's DBA steps;
               pose_dtw, pose_dtw_distance, pairwise_pose_dtw, pose_cost_matrix
- ``take_lags``, ``take_segments``  a take's lag profile (for its period), and a take cut into
               occurrences of one template (a one-pass DTW with a filler)

And what the kernels run on: ``parallel`` (the process-wide thread pool of the nogil kernels),
``blas_threads`` (one BLAS thread while the pose kernels' products run on the pool), ``cache``
(drops numba's cache when any of these sources changes, see below).

Helpers: ``inline="always"`` is for helpers that take a function (a local cost is handed to
the loop that uses it, so numba compiles one loop per cost), for scalar helpers (the step
patterns, the band), and for a pass body that a constant argument specialises once per kernel
call (DBA's pass kind, the filter with or without derivatives). A helper that takes arrays and
runs inside a loop is a plain ``@njit`` function, which LLVM inlines where it pays: numba's own
inlining adds reference counting of every array argument at every call, which made the DBA
passes 9% and the Kalman filter 1.7-2.6x slower (measured).

numba's cache: numba notices an edit only to a function's own file, while a kernel's cached
machine code also holds the helpers it calls from the other modules (DBA's kernels hold the
cells of ``dtw``). On import this package therefore deletes ``kernels/__pycache__/*.nbi|*.nbc``
whenever any source here has changed since they were compiled (``cache``): nothing to delete by
hand after editing a kernel, except in a ``NUMBA_CACHE_DIR`` of your own.
"""

from mocap_studio.kernels.cache import drop_stale_cache

drop_stale_cache()
