"""Array layouts shared by the compiled parts of the steady-state method: the drive
parameters d, the component table ct, the cycle sums out, the work rows of the internal
states, a setpoint's solution row and best evaluation, status codes and iteration limits."""

# drive parameters (float array d)
D_A01, D_A02, D_INVQ1, D_INVQ2, D_K1, D_K2, D_DT, D_CYC1, D_CYC2, D_TOL, D_A2GUESS, D_W1, D_W2 = range(13)
D_SIZE = 13
# component table (int array ct, one row per force component)
C_ENTRY, C_AUX, C_P0, C_NP, C_X0, C_NX = range(6)
# cycle sums (array out)
S_F, S_FQ1, S_FV1, S_FQ2, S_FV2, S_FMAX, S_FMIN, S_GMIN, S_CONTACT, S_FAIL, S_STEPS, S_REJECTED = range(12)
S_SIZE = 12
# solution row per setpoint (array rows)
R_Z, R_S1, R_S2, R_V1, R_D1, R_V2, R_D2, R_FMEAN, R_FMAX, R_FMIN, R_GMIN, R_CONTACT, R_RES, R_EVALS, \
    R_STATUS = range(15)
R_SIZE = 15
# the best evaluation of a setpoint (array best)
B_Z, B_RES, B_S2, B_SIGNED, B_OUT = range(5)
B_SIZE = B_OUT + S_SIZE
# status codes of a setpoint
OK, NO_UPPER, NO_LOWER, NO_CONVERGENCE, NOT_FINITE, FOLD = 0, 1, 2, 3, 4, 5
FATAL = (NO_UPPER, NO_LOWER, NO_CONVERGENCE, NOT_FINITE)
MAX_BRENT = 100
MAX_SEARCH = 60
MAX_INNER = 60
MAX_INNER_SECANT = 12
S2_MIN, S2_MAX = 1e-6, 2.0     # bounds of A_2/A0_2 in the inner solve
MAX_BRANCH_CHANGES = 5
MAX_EVENTS = 8          # branch changes located within one sample interval
MAX_LOCATE = 80
LOCATE_TOL = 1e-13      # of the sample interval
# rows of the work array (n_aux columns each)
W_K = 0                 # the seven stages, rows 0-6
W_XN, W_XS, W_FS, W_XE, W_FE, W_TMP, W_XA, W_ATOL, W_XI, W_RTOL = range(7, 17)
W_ROWS = 17           # (W_ATOL, W_RTOL: the tolerances of each internal state, set by the caller)
