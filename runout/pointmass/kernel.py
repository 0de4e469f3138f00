"""Member kernels: one complete run (main point and its sub-points) and the ensemble drivers.

:func:`integrate_member` runs member ``m`` (parameters ``prm2[m]``, start ``start2[m]``, terrain
parameters ``fp2[m]``) and writes its results into ``out[m]``. :func:`run_parallel` runs many members
on threads; :func:`run_serial` is the same loop without threads (single runs, and Dask
chunks, whose workers already run side by side), in Python. Members share nothing but read-only inputs,
and each writes only its own rows, so the results do not depend on the number of threads or on chunking.

The drivers take four groups: ``members`` (indices into the member arrays), ``inputs = (tcode, fp2, tb,
prm2, start2, num, geo, tol)`` (terrain code, per-member surface parameters, surface table or None,
per-member parameter rows, start rows, numerics, grid geometry, integrator tolerances or None),
``outputs = (rec, vis_node, vis_v, out)`` and the visit capacity per member ``vis_cap``.

The effects and the terrain are run-time switches and codes: one compilation serves every effect set
and every surface of a family. Two choices are made when numba compiles the kernel, from the types of
the inputs: the surface family (``tb`` None: the analytic surfaces; a table: the DEM,
:func:`runout.pointmass.surfaces.surface_inline`) and the integrator (``tol`` None: RK4, else
Dormand-Prince, :func:`runout.pointmass.steppers.advance`), so that a run compiles only the code it
can reach: at most four variants, each compiled once and cached, the first of them in a cold run.

Compile time (numba finalises every compiled function by linking in all its callees and optimising and
generating machine code for the whole): the call chain above the point's life is one compiled function,
:func:`integrate_member` (the attempt inlined, the serial driver a Python loop).
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np
from numba import njit
from numba.extending import overload

from runout.pointmass.layout import (
    K_DROPPED,
    K_LIFT,
    K_NEXTID,
    K_NMAIN,
    K_NPEND,
    K_NREC,
    K_NVIS,
    K_OVERFLOW,
    K_REJECTED,
    K_STEPS,
    N_CTR,
    N_DT,
    N_OUT,
    N_PEND,
    N_RECORD,
    N_TMAX,
    O_DROPPED,
    O_LIFT_STEPS,
    O_MASS,
    O_MASS_TOTAL,
    O_POINTS,
    O_REASON,
    O_RECORDS,
    O_REJECTED,
    O_S,
    O_SH,
    O_STEPS,
    O_T,
    O_VISITS,
    O_VMAX,
    O_VMAX_ALL,
    O_WIDTH,
    O_X,
    O_X0,
    O_Y,
    O_Y0,
    O_Z,
    O_Z0,
    P_SP_DEPTH,
    P_SP_INTERVAL,
    P_SP_MAXPTS,
    Q_CURSOR,
    Q_DEPTH,
    Q_ID,
    Q_M,
    Q_PARENT,
    Q_S,
    Q_SH,
    Q_T,
    Q_U,
    Q_W,
    Q_WEIGHT,
    Q_X,
    Q_Y,
    S_M,
    S_U,
    S_W,
    S_X,
    S_Y,
    ST_M,
    ST_S,
    ST_SH,
    ST_X,
    ST_Y,
)
from runout.pointmass.point import MAIN_PLAIN, MAIN_STORED, SUB_POINT, integrate_point
from runout.pointmass.rasterize import compact_visits
from runout.pointmass.surfaces import data_pointer, table_view

#: columns of the surface parameter rows the kernel reads (rows are padded with zeros to this width)
FP_SIZE = 12


def row_values(a2, m):
    """Row ``m`` of a per-member table (parameter or surface rows) as the step reads it (``row[k]``).

    Compiled (:func:`_row_values_impl`): a pointer to the row's first value. A pointer has no reference
    count and is one argument of the step's calls, where a tuple of the row's values is one argument per
    value (25 parameters and 12 surface values stored on the stack at every call of the right-hand side)
    and an array view seven words and a reference-count call on entry and exit (measured: the pointers
    take 10-15 % off a step against the tuples). It borrows ``a2``: the drivers hold it in their
    ``inputs`` for the whole call. As plain Python (the traced runs) it is the row as a tuple.
    """
    return tuple(a2[m])


@overload(row_values)
def _row_values_impl(a2, m):
    def impl(a2, m):
        return data_pointer(a2[m].ctypes)
    return impl


@njit(cache=True, inline="always", error_model="numpy")
def _member_attempt(m, tol, inp, start2, record, rec, spreading, cap_vis, cap_main):
    """One attempt at member ``m`` with buffers of the given capacities (the caller retries on overflow).

    ``inp = (ter, prm, num, geo)`` as :func:`runout.pointmass.point.integrate_point` takes it. The main
    point (``k = -1``) and then its pending sub-points run through one call of ``integrate_point``:
    inlined here (and this function into :func:`integrate_member`), the point's code is compiled once.
    """
    prm = inp[1]
    ctr = np.zeros(N_CTR, dtype=np.int64)
    ctr[K_NEXTID] = 1
    if spreading:
        pend = np.empty((max(int(prm[P_SP_MAXPTS]) - 1, 1), N_PEND))
    else:
        pend = np.empty((1, N_PEND))
    mp = np.empty((cap_main, 3))
    env = np.zeros((2, 1))
    bin_m = prm[P_SP_INTERVAL] if spreading else 1.0
    loc_node = np.empty(cap_vis, dtype=np.int64)
    loc_v = np.empty(cap_vis)
    o = np.zeros(N_OUT)
    s = start2[m]
    total = 0.0
    vmax_all = 0.0
    width = 0.0
    k = -1
    while True:
        if k < 0:
            pt = (np.int64(0), np.int64(-1), np.int64(0), 1.0, np.int64(0),
                  np.int64(MAIN_STORED if spreading else MAIN_PLAIN))
            st0 = (s[S_X], s[S_Y], s[S_U], s[S_W], s[S_M], 0.0, 0.0)
            t0 = 0.0
        else:
            q = pend[k]
            pt = (np.int64(q[Q_ID]), np.int64(q[Q_PARENT]), np.int64(q[Q_DEPTH]), q[Q_WEIGHT],
                  np.int64(q[Q_CURSOR]), np.int64(SUB_POINT))
            st0 = (q[Q_X], q[Q_Y], q[Q_U], q[Q_W], q[Q_M], q[Q_S], q[Q_SH])
            t0 = q[Q_T]
        reason, t_end, st, z_end, z0, vmax = integrate_point(
            tol, pt, st0, t0, inp, (rec, loc_node, loc_v, ctr, pend, mp, env), (record, bin_m))
        if k < 0:
            o[O_T] = t_end
            o[O_X] = st[ST_X]
            o[O_Y] = st[ST_Y]
            o[O_Z] = z_end
            o[O_Z0] = z0
            o[O_X0] = s[S_X]
            o[O_Y0] = s[S_Y]
            o[O_SH] = st[ST_SH]
            o[O_S] = st[ST_S]
            o[O_VMAX] = vmax
            o[O_MASS] = st[ST_M]
            o[O_REASON] = reason
            total = st[ST_M]
            vmax_all = vmax
            if ctr[K_NPEND] == 0 or ctr[K_OVERFLOW] != 0:
                break
            env = np.zeros((2, int(mp[ctr[K_NMAIN] - 1, 2] / bin_m) + 1))
        else:
            total += q[Q_WEIGHT] * st[ST_M]
            if vmax > vmax_all:
                vmax_all = vmax
        k += 1
        if k >= ctr[K_NPEND] or ctr[K_OVERFLOW] != 0:
            for b in range(env.shape[1]):
                if env[0, b] - env[1, b] > width:
                    width = env[0, b] - env[1, b]
            break
    o[O_MASS_TOTAL] = total
    o[O_VMAX_ALL] = vmax_all
    o[O_WIDTH] = width
    o[O_POINTS] = 1 + ctr[K_NPEND]
    o[O_DROPPED] = ctr[K_DROPPED]
    o[O_STEPS] = ctr[K_STEPS]
    o[O_REJECTED] = ctr[K_REJECTED]
    o[O_RECORDS] = ctr[K_NREC]
    o[O_LIFT_STEPS] = ctr[K_LIFT]
    return ctr, loc_node, loc_v, o


@njit(cache=True, nogil=True, error_model="numpy")
def integrate_member(i, m, inputs, outputs, vis_cap):
    """Run member ``m``; the ``i``-th of this call, its distinct visits go to ``vis_*[i * vis_cap:]``.

    ``out[m, O_VISITS]`` is the number of distinct nodes the member reached; if it exceeds ``vis_cap``,
    only the first ``vis_cap`` (by node index) are stored and the caller reruns the member with a larger
    buffer.
    """
    tcode, fp2, tb, prm2, start2, num, geo, tol = inputs
    rec, vis_node, vis_v, out = outputs
    # the member's rows as pointers and the table as a view, none reference-counted (row_values,
    # surfaces.table_view): an array passed down the (not inlined) calls of the step costs two
    # reference-count updates per call and argument; ``inputs`` keeps all three alive
    prm = row_values(prm2, m)
    fp = row_values(fp2, m)
    inp = ((tcode, fp, table_view(tb)), prm, num, geo)
    record = num[N_RECORD] != 0.0 and m == 0
    spreading = prm[P_SP_DEPTH] > 0.0
    # np.int64: a literal 1024 would type the first call of _member_attempt with Literal[int](1024) and
    # the retry with int64, two compilations of it (measured: ~2-3 s of CPU on a cold cache)
    cap_vis = np.int64(1024)
    cap_main = int(min(num[N_TMAX] / num[N_DT], 65536.0)) + 64 if spreading else 1
    while True:
        ctr, loc_node, loc_v, o = _member_attempt(m, tol, inp, start2, record, rec, spreading, cap_vis, cap_main)
        if ctr[K_OVERFLOW] == 0:
            break
        cap_vis *= 4
        cap_main *= 4
    for k in range(N_OUT):
        out[m, k] = o[k]
    distinct = compact_visits(loc_node, loc_v, ctr[K_NVIS])
    out[m, O_VISITS] = distinct
    base = i * vis_cap
    for k in range(min(distinct, vis_cap)):
        vis_node[base + k] = loc_node[k]
        vis_v[base + k] = loc_v[k]


#: members per chunk of the parallel driver, handed out to the threads as they become free (one equal
#: share per thread up front would not do: members differ several-fold in their steps, and a thread
#: descheduled on a shared machine would hold up the block's end)
PARALLEL_CHUNK = 4


def run_parallel(members, inputs, outputs, vis_cap, chunk=PARALLEL_CHUNK):
    """Run ``members`` on ``numba.get_num_threads()`` threads (same results as :func:`run_serial`).

    Python threads, each taking the next ``chunk`` members when it becomes free, call the compiled
    :func:`integrate_member`, which releases the GIL (``nogil``), so the members run side by side. A
    ``numba.prange`` driver did the same but was a compilation of its own: its loop body and the
    driver each link in the whole kernel and generate its machine code again (~3.5 s of CPU on a cold
    cache, for every surface family and integrator).
    """
    n = members.size
    threads = min(numba.get_num_threads(), (n + chunk - 1) // chunk)
    if threads <= 1:
        run_serial(members, inputs, outputs, vis_cap)
        return
    lock = threading.Lock()
    cursor = [0]

    def work():
        while True:
            with lock:
                a = cursor[0]
                cursor[0] = a + chunk
            if a >= n:
                return
            for i in range(a, min(a + chunk, n)):
                integrate_member(i, members[i], inputs, outputs, vis_cap)

    with ThreadPoolExecutor(threads) as pool:
        for done in [pool.submit(work) for _ in range(threads)]:
            done.result()


def run_serial(members, inputs, outputs, vis_cap):
    """Run ``members`` one after the other (same results as :func:`run_parallel`).

    A Python loop over the compiled :func:`integrate_member`: a compiled serial driver would be one
    more level of the call chain for numba to compile, which (linking in the whole kernel and
    optimising and generating its machine code again) took ~0.8 s of CPU on a cold cache; a call from
    Python costs microseconds against the member's milliseconds of integration.
    """
    for i in range(members.size):
        integrate_member(i, members[i], inputs, outputs, vis_cap)
