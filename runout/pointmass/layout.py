"""Array layouts shared by the point-mass kernels and their Python wrappers.

The kernels take plain float64 arrays; these constants name their columns so that no configuration is
looked up inside a hot loop. One *member* of an ensemble is one complete run (a main point and the
sub-points it branches into); its physical parameters form one row of the member parameter array.

Member parameters (``prm``, one row per member)
    ``P_MU, P_MU_S``: kinetic and static Coulomb coefficients (-).
    ``P_B, P_B_MASS``: viscous coefficient and its reading (0: force B in N s/m, divided by the current
    mass; 1: per unit mass b in 1/s).
    ``P_C, P_C_MASS``: turbulent coefficient and its reading (0: force C in kg/m, divided by the mass;
    1: per unit mass c in 1/m).
    ``P_AE, P_AD, P_ENT_REL, P_ENT_BOTH``: entrainment rate alpha_e, deposition rate alpha_d, reading
    (0: dM/ds = alpha, kg/m; 1: dM/ds = alpha M, 1/m) and momentum choice (0: -v dM/dt only for gain;
    1: for both signs).
    ``P_SP_*``: spreading (interval, offset, speed model, epsilon, k_a, thickness factor, depth limit,
    mass share, point limit).

Numerics (``num``, one array for all members): see the ``N_*`` constants.

Per-member results (``out``, one row per member): see the ``O_*`` constants; end reasons in
``REASON_*``.
"""

from __future__ import annotations

#: gravitational acceleration (m/s^2), as in physics.md
GRAVITY = 9.81

# -- member parameters ---------------------------------------------------------------------------------
P_MU = 0
P_MU_S = 1
P_B = 2
P_B_MASS = 3
P_C = 4
P_C_MASS = 5
P_AE = 6
P_AD = 7
P_ENT_REL = 8
P_ENT_BOTH = 9
P_SP_INTERVAL = 10
P_SP_OFFSET = 11
P_SP_MODE = 12
P_SP_EPS = 13
P_SP_KA = 14
P_SP_HFAC = 15
P_SP_DEPTH = 16
P_SP_SHARE = 17
P_SP_MAXPTS = 18
# effect switches (1.0: the effect's law fills its slots, 0.0: the slot's no-op), written by the effects'
# ``pack`` (runout.pointmass.protocol); the kernel reads them once per slot call
P_ON_FRICTION = 19
P_ON_CURVATURE = 20
P_ON_VISCOUS = 21
P_ON_TURBULENT = 22
P_ON_ENTRAINMENT = 23
P_ON_SPREADING = 24
N_PARAMS = 25

# -- the state of a point (a 7-tuple in the kernels) ----------------------------------------------------
ST_X = 0           # horizontal position, m
ST_Y = 1
ST_U = 2           # horizontal velocity, m/s
ST_W = 3
ST_M = 4           # mass, kg
ST_S = 5           # slid path length along the surface, m
ST_SH = 6          # horizontal path length, m
N_STATE = 7

# -- the derivative of a state and the quantities the integrator checks (a 16-tuple, rhs) ---------------
D_X = 0            # the first N_STATE entries are the time derivatives of the state entries ST_*
D_Y = 1
D_U = 2
D_W = 3
D_M = 4
D_S = 5            # signed speed (continued through a stop inside a step)
D_SH = 6           # signed horizontal speed
D_Z = 7            # elevation, m
D_SPEED = 8        # |v|, m/s
D_NORMAL = 9       # constraint normal force per unit mass (g + Q)/W; negative: lift-off
D_STIFF = 10       # stiffness rate of the RK4 sub-step guard, 1/s
D_STATUS = 11      # terrain status (0 valid, 1 outside, 2 nodata)
D_FRICTION = 12    # Coulomb deceleration mu N / M, m/s^2
D_DVDT = 13        # rate of change of the speed, m/s^2
D_B1 = 14          # speed-proportional deceleration coefficient b + k_m, 1/s
D_C = 15           # quadratic deceleration coefficient c, 1/m
N_DERIV = 16

# -- start state (one row per member) ----------------------------------------------------------------
S_X = 0
S_Y = 1
S_U = 2
S_W = 3
S_M = 4
N_START = 5

# -- numerics ------------------------------------------------------------------------------------------
N_DT = 0           # fixed step (rk4) or largest step (dopri5), s
N_TMAX = 1         # time limit, s
N_METHOD = 2       # 0 rk4, 1 dopri5
N_RTOL = 3         # dopri5 relative tolerance
N_ATOL_X = 4       # dopri5 absolute tolerance on positions, m
N_ATOL_V = 5       # dopri5 absolute tolerance on velocities, m/s
N_MIN_MASS = 6     # a point whose mass falls to this fraction of its start mass is exhausted
N_MIN_SPEED = 7    # optional stop speed for runs without friction (0: off), m/s
N_RECORD = 8       # 1: record the path of member 0
N_MAX_SUB = 9      # largest number of stability sub-steps per rk4 step
N_STOP_RTOL = 10   # a velocity reversal is a stop when |v| at the root < this x the speed at step start
N_LIFT_END = 11    # 1: a negative normal force ends the path (lift_off); 0: the point keeps to the surface
N_LIFT_HEIGHT = 12  # lift-off tolerance, m: 0 ends at the first negative normal force (exact surfaces);
                    # > 0 (DEMs) ends once the flight height of a free point exceeds it
N_SIZE = 13

METHOD_RK4 = 0
METHOD_DOPRI5 = 1

# -- grid geometry for the hazard rasters ---------------------------------------------------------------
G_X0 = 0
G_Y0 = 1
G_DX = 2
G_NCOLS = 3
G_NROWS = 4
N_GRID = 5

# -- per-member results --------------------------------------------------------------------------------
O_T = 0            # end time of the main point, s
O_X = 1            # final position of the main point, m
O_Y = 2
O_Z = 3
O_Z0 = 4           # start elevation, m
O_X0 = 5
O_Y0 = 6
O_SH = 7           # horizontal path length of the main point, m
O_S = 8            # slid (surface) path length of the main point, m
O_VMAX = 9         # largest speed of the main point, m/s
O_MASS = 10        # final mass of the main point, kg
O_MASS_TOTAL = 11  # final mass of every mass-carrying point, kg
O_WIDTH = 12       # largest width of the branch envelope across the main path, m
O_POINTS = 13      # number of points (main + sub-points)
O_DROPPED = 14     # sub-points not spawned because of the point limit
O_STEPS = 15       # accepted steps summed over all points (member-steps)
O_REJECTED = 16    # rejected dopri5 steps
O_VISITS = 17      # visit entries needed (if larger than the buffer, the member is rerun)
O_RECORDS = 18     # path records needed (member 0 in record mode)
O_REASON = 19      # end reason of the main point (REASON_*)
O_VMAX_ALL = 20    # largest speed of any point, m/s
O_LIFT_STEPS = 21  # accepted steps that ended with a negative normal force (lift_off = "continue")
N_OUT = 22

REASON_RUNNING = 0
REASON_STOPPED = 1
REASON_LEFT_GRID = 2
REASON_NODATA = 3
REASON_MASS_EXHAUSTED = 4
REASON_LIFT_OFF = 5
REASON_TIME_LIMIT = 6

REASON_NAMES = {
    REASON_RUNNING: "running",
    REASON_STOPPED: "stopped",
    REASON_LEFT_GRID: "left_grid",
    REASON_NODATA: "nodata",
    REASON_MASS_EXHAUSTED: "mass_exhausted",
    REASON_LIFT_OFF: "lift_off",
    REASON_TIME_LIMIT: "time_limit",
}

# -- path records (record mode) ------------------------------------------------------------------------
R_T = 0
R_ID = 1
R_PARENT = 2
R_X = 3
R_Y = 4
R_Z = 5
R_S = 6
R_SH = 7
R_V = 8
R_M = 9
R_REASON = 10      # 0 while moving; the end reason on a point's last record
R_WEIGHT = 11      # 1 for a mass-carrying point, 0 for a tracer
N_REC = 12

# -- per-member kernel counters (``ctr``, int64) -----------------------------------------------------------
K_NREC = 0         # path records written (or needed)
K_NVIS = 1         # visit entries used
K_NPEND = 2        # sub-points spawned (rows of ``pend``)
K_NEXTID = 3       # id of the next sub-point
K_DROPPED = 4      # sub-points not spawned (point limit)
K_STEPS = 5        # accepted steps
K_REJECTED = 6     # rejected dopri5 steps
K_NMAIN = 7        # main-path vertices stored
K_LIFT = 8         # accepted steps that ended with a negative normal force
K_OVERFLOW = 9     # 1: a buffer was full (the member is rerun with larger ones)
N_CTR = 10

# -- pending sub-points (``pend`` rows, FIFO) ------------------------------------------------------------
Q_X = 0
Q_Y = 1
Q_U = 2
Q_W = 3
Q_M = 4
Q_T = 5            # spawn time, s
Q_DEPTH = 6
Q_PARENT = 7
Q_CURSOR = 8       # main-path segment to start projections from
Q_WEIGHT = 9       # 1 mass-carrying, 0 tracer
Q_S = 10
Q_SH = 11
Q_ID = 12
N_PEND = 13
