"""numba kernels (``nogil=True, cache=True``, no Python objects inside) for DTW, DBA and the
Kalman filter, in three layers as stumpy has them: ``@njit`` loops, ``@njit`` drivers, and the
validating Python functions that callers import.

The Python functions:
- ``dtw``      dtw_distance, dtw_normalized_distance, dtw_distances_to, dtw_path (docs/method.md §5, §8)
- ``dba``      dba, dba_many, medoid_index (docs/method.md §5)
- ``kalman``   local_level_filter, _smooth, _loglik, _score, and the kernels ``core.la`` runs:
              the whole Kalman family (filter, smoother, score, BFGS fit) in one module
- ``pose_dtw`` pose_dtw, pose_dtw_distance, pairwise_pose_dtw, pose_cost_matrix
- ``parallel`` the process-wide thread pool the nogil kernels run on

The kernels, one concept a module:
- ``band``          the Sakoe-Chiba band (half-width ``window``) of every DTW and DBA kernel
- ``local_cost``    |x - y|, eq. 6's angle difference, the Euclidean norm; metric codes
- ``step_pattern``  one cell of symmetric2 (ours), symmetric1 (pose DTW) and tslearn's recursion
- ``lanes``         K DTW matrices filled side by side, innermost loop over the K series
- ``dtw_distance``  1-D distances: one pair (anti-diagonal sweep), one series against K
- ``dtw_path``      the warping path (step bytes, backtrack); distances of (N, d) series
- ``medoid``        the DTW medoid, DBA's start
- ``dba_passes``    DBA's batched, pruned alignments of the average against its K series
- ``dba_update``    the mean update and the upper bounds the next pass prunes with
- ``dba_kernel``    the DBA iterations: the method's run, tslearn's replay, the multivariate run
- ``pose_dtw``      DTW of pose sequences (NA-rot, docs/method.md §12; the 3D measures, §13)
- ``pose_dba``      NA-rot's alignment sums and chordal mean update
- ``take_lags``     a take's lag profile (how unlike itself it is ℓ frames later), for its period
- ``take_segments`` a take cut into occurrences of one template: a one-pass DTW with a filler
- ``pose_kinematics``, ``pose_errors``, ``euler``  root-relative positions, per-frame 3D
                    errors, quaternions to Tait-Bryan angles (docs/method.md §9, §12, §13)
- ``blas_threads``  one BLAS thread while the pose kernels' products run on the pool
- ``cache``         drops numba's cache when any of these sources changes (see below)

Helpers: ``inline="always"`` is for helpers that take a function (a local cost is handed to
the loop that uses it, so numba compiles one loop per cost: ``local_cost``), for scalar helpers
(``step_pattern``, ``band``), and for a pass body that a constant argument specialises once per
kernel call (DBA's pass kind, the filter with or without derivatives). A helper that takes
arrays and runs inside a loop is a plain ``@njit`` function, which LLVM inlines where it pays:
numba's own inlining adds reference counting of every array argument at every call, which made
the DBA passes 9% and the Kalman filter 1.7-2.6x slower (measured).

numba's cache: numba notices an edit only to a function's own file, while a kernel's cached
machine code also holds the helpers it calls from the other modules. On import this package
therefore deletes ``kernels/__pycache__/*.nbi|*.nbc`` whenever any source here has changed
since they were compiled (``cache``): nothing to delete by hand after editing a kernel, except
in a ``NUMBA_CACHE_DIR`` of your own.
"""

from mocap_studio.kernels.cache import drop_stale_cache

drop_stale_cache()
