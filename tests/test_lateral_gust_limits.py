"""What a linear aileron law can do in side gusts on the rudderless Zagi: two analyses.

Table E.1 gives the Zagi a weathercock derivative C_n_beta = -0.0004 and no rudder, so the
only yawing moment the pilot has is the ailerons' adverse yaw, fifty times weaker than
their rolling moment. Two consequences, checked here on the 6-DoF Jacobian at the default
approach (13 m/s, 4 deg descent):

1. Holding the wings level against a sideslip (the aileron cancels the dihedral moment)
   adds the adverse yaw of that aileron to the weathercock term: the roll-held
   sideslip/yaw pair is stable only for C_n_beta > C_n_delta_a * C_l_beta / C_l_delta_a
   (= +0.00056 for the Zagi). The book's value is below it.
2. Even a linear aileron law that knows the full lateral state *and the gust* (LQR on the
   decoupled lateral model with a first-order Dryden side gust appended as a state)
   cannot keep the touchdown criteria of docs/landing.md (|lateral| <= 2 m, |roll| <= 10 deg)
   in light MIL-F-8785C turbulence at 10 m: every Bryson weighting on the grid leaves an
   RMS cross-track error of metres or an RMS roll of tens of degrees. With a weathercock
   derivative a few times the critical one the same design holds the centreline to
   decimetres.

3. On the realistic plant (the |delta_e| drag's trim, the aileron behind its servo, the
   rotational gusts p_g and r_g) the same bound falls from P = 0.30 to 0.12.
4. That design flies at about 12 deg RMS of sideslip on the realistic plant, and passes the
   plant's 25 deg sideslip limit in about 59 % of 25 s approaches (10 % on the ideal
   plant), which the bound does not count.

This bounds the design family of the reference autopilots (linear lateral laws on the
decoupled lateral model, aileron only), not the airframe: the learned PPO policy, which
is nonlinear and uses all three controls together, holds the centreline to about half a
metre in the same turbulence (see the evaluation table in the README), flying past 25 deg
of sideslip in 13 % of its steps there, outside the small-angle aerodynamics
(docs/plant.md, the sideslip limit).
"""

import math

import numpy as np
import scipy.linalg as sl

import zagi

BOOK_C_N_BETA = -0.0004


def lateral_model(c_n_beta: float, deflection_drag: str = "linear"):
    airframe = zagi.Airframe(c_n_beta=c_n_beta, deflection_drag=deflection_drag)
    trim = zagi.trim(13.0, gamma=math.radians(-4.0), airframe=airframe)
    lateral = zagi.linearize(trim).lateral()
    assert lateral.state_names == ["v", "p", "r", "phi", "psi"]
    return airframe, trim, lateral.a, lateral.b


def critical_c_n_beta() -> float:
    af = zagi.Airframe().to_dict()
    return af["c_n_delta_a"] * af["c_ell_beta"] / af["c_ell_delta_a"]


def roll_held_eigenvalues(c_n_beta: float) -> np.ndarray:
    """(v, r) with p = phi = 0 held by the aileron that zeroes the rolling moment."""
    _, _, a, b = lateral_model(c_n_beta)
    v, p, r = 0, 1, 2
    # delta_a = -(A[p, v] v + A[p, r] r) / B[p] keeps p-dot = 0.
    da = -np.array([a[p, v], a[p, r]]) / b[p, 0]
    m = np.array(
        [
            [a[v, v] + b[v, 0] * da[0], a[v, r] + b[v, 0] * da[1]],
            [a[r, v] + b[r, 0] * da[0], a[r, r] + b[r, 0] * da[1]],
        ]
    )
    return np.linalg.eigvals(m)


def test_the_critical_weathercock_derivative_decides_roll_held_stability():
    critical = critical_c_n_beta()
    assert 0.0004 < critical < 0.0007  # +0.00056 for Table E.1
    assert roll_held_eigenvalues(BOOK_C_N_BETA).real.max() > 0.2
    assert roll_held_eigenvalues(0.8 * critical).real.max() > 0.0
    assert roll_held_eigenvalues(1.25 * critical).real.max() < 0.0


def full_information_bound(c_n_beta: float, realistic: bool = False) -> dict[str, float]:
    """The best Gaussian estimate of P(|y| <= 2 m and |phi| <= 10 deg) over a grid of
    Bryson weights, for LQR with the side gust as a known state, and its RMS figures.

    ``realistic``: the realistic plant (docs/plant.md): the |delta_e| drag's trim, the aileron
    behind the elevon servo (omega0 100 rad/s, zeta 1.71; its two states known to the law)
    and the rotational gusts p_g (an Ornstein-Uhlenbeck state, T_p = 4b/(pi V)) and
    r_g = (v_g - z)/(V T_r), z the side gust lagged by T_r = 3b/(pi V), entering the
    aerodynamic terms only (the rigid-body kinematics keep the body rates)."""
    airframe, trim, a, b = lateral_model(c_n_beta, "absolute" if realistic else "linear")
    gust = zagi.dryden_parameters("light", 10.0)
    sigma, length, va = gust["sigma_v"], gust["l_v"], 13.0
    u, w = trim.state["u"], trim.state["w"]
    span = airframe.to_dict()["span"]
    # States (v, p, r, phi, psi, y, v_gust[, p_g, z, delta_a, delta_a_dot]); the gusts enter
    # the aerodynamic terms as -v_gust, -p_g, -r_g.
    n = 11 if realistic else 7
    aa = np.zeros((n, n))
    aa[:5, :5] = a
    aa[:3, 6] = -a[:3, 0]
    aa[5, 0], aa[5, 3], aa[5, 4] = 1.0, -w, u  # y-dot = v - w phi + u psi (small angles)
    aa[6, 6] = -va / length
    g = np.zeros((n, 2))
    g[6, 0] = sigma * math.sqrt(2.0 * va / length)
    bb = np.zeros((n, 1))
    if realistic:
        # The aerodynamic part of the p and r columns: v-dot = p w - r u + Y/m + ...
        aero_p = a[:3, 1] - np.array([w, 0.0, 0.0])
        aero_r = a[:3, 2] - np.array([-u, 0.0, 0.0])
        t_p, t_r = 4.0 * span / (math.pi * va), 3.0 * span / (math.pi * va)
        sigma_p = gust["sigma_w"] * math.pi * math.sqrt(0.1 / span) * (math.pi / (4 * span)) ** (1 / 6) / gust["l_w"] ** (1 / 3)
        aa[:3, 7] = -aero_p
        aa[7, 7] = -1.0 / t_p
        g[7, 1] = sigma_p * math.sqrt(2.0 / t_p)
        # r_g = (v_gust - z) / (V T_r), z-dot = (v_gust - z) / T_r.
        aa[:3, 6] += -aero_r / (va * t_r)
        aa[:3, 8] = aero_r / (va * t_r)
        aa[8, 6], aa[8, 8] = 1.0 / t_r, -1.0 / t_r
        # The aileron behind its servo: delta_a is a state, its command the input.
        omega, zeta = 100.0, 1.71
        aa[:5, 9] = b[:, 0]
        aa[9, 10] = 1.0
        aa[10, 9], aa[10, 10] = -omega**2, -2 * zeta * omega
        bb[10, 0] = omega**2
    else:
        bb[:5] = b
    best = {"probability": 0.0}
    for y_max in (0.1, 0.3, 1.0, 3.0):
        for phi_max in (3.0, 5.0, 10.0, 15.0, 30.0):
            for da_max in (0.05, 0.15, 0.25):
                q = np.zeros((n, n))
                q[3, 3], q[5, 5] = 1 / math.radians(phi_max) ** 2, 1 / y_max**2
                if realistic:
                    q[9, 9] = 1e-6  # the servo states: observable, weightless
                r = np.array([[1 / da_max**2]])
                p = sl.solve_continuous_are(aa, bb, q, r)
                k = np.linalg.solve(r, bb.T @ p)
                closed = aa - bb @ k
                assert np.linalg.eigvals(closed).real.max() < 0
                x = sl.solve_continuous_lyapunov(closed, -g @ g.T)
                rms_y, rms_phi = math.sqrt(x[5, 5]), math.degrees(math.sqrt(x[3, 3]))
                prob = math.erf(2.0 / (rms_y * math.sqrt(2))) * math.erf(10.0 / (rms_phi * math.sqrt(2)))
                if prob > best["probability"]:
                    rms_beta = math.degrees(math.sqrt(x[0, 0]) / va)  # beta ~ v / V
                    best = {"probability": prob, "rms_y": rms_y, "rms_phi_deg": rms_phi, "rms_beta_deg": rms_beta,
                            "closed": closed, "noise": g, "covariance": x}
    return best


def test_light_turbulence_exceeds_what_a_linear_aileron_law_can_hold():
    book = full_information_bound(BOOK_C_N_BETA)
    assert book["probability"] < 0.5, book
    assert book["rms_y"] > 2.0 or book["rms_phi_deg"] > 10.0, book


def test_a_weathercock_derivative_above_the_critical_one_holds_the_centreline():
    stable = full_information_bound(4.0 * critical_c_n_beta())
    assert stable["probability"] > 0.95, stable
    assert stable["rms_y"] < 1.0, stable


def test_the_realistic_plant_lowers_the_bound():
    # Servo lag and the rotational gusts (sigma_p about 0.27 rad/s at 10 m) leave a linear
    # aileron law with full information less than on the ideal plant: P about 0.12 (RMS
    # cross-track 8.0 m, roll 12.2 deg) against 0.30 (3.9 m, 8.8 deg). That is the bound the
    # reference autopilots' light-turbulence results (0-1 % on the realistic plant) are
    # measured against; it counts the lateral criteria only. Its design flies at about 12 deg
    # RMS of sideslip (8.5 on the ideal plant).
    ideal = full_information_bound(BOOK_C_N_BETA)
    realistic = full_information_bound(BOOK_C_N_BETA, realistic=True)
    assert realistic["probability"] < ideal["probability"], (ideal, realistic)
    assert realistic["probability"] < 0.5, realistic
    assert 10.0 < realistic["rms_beta_deg"] < 14.0 and realistic["rms_beta_deg"] > ideal["rms_beta_deg"], (ideal, realistic)


def _share_past_sideslip(bound: dict, limit_deg: float, duration: float, runs: int = 1000) -> float:
    """Of ``runs`` simulations of the bound's linear closed loop (Euler-Maruyama, 5 ms),
    each ``duration`` s from its stationary distribution, the share whose |beta| passes
    ``limit_deg``."""
    a, g, x = bound["closed"], bound["noise"], bound["covariance"]
    rng = np.random.default_rng(0)
    dt = 0.005
    state = (np.linalg.cholesky(x + 1e-12 * np.eye(len(x))) @ rng.standard_normal((len(x), runs))).T
    largest = np.abs(state[:, 0])
    for _ in range(int(duration / dt)):
        state = state + dt * state @ a.T + math.sqrt(dt) * rng.standard_normal((runs, g.shape[1])) @ g.T
        largest = np.maximum(largest, np.abs(state[:, 0]))
    return float(np.mean(np.degrees(largest / 13.0) > limit_deg))


def test_the_bounds_own_design_passes_the_sideslip_limit_in_most_approaches():
    """The realistic plant ends an episode past 25 deg of sideslip (docs/plant.md). The
    full-information design of the bound meets that in about 59 % of 25 s stretches of light
    turbulence (a final approach's length) on the realistic plant, and about 10 % on the ideal
    one: the bound's P = 0.12 does not count it."""
    realistic = _share_past_sideslip(full_information_bound(BOOK_C_N_BETA, realistic=True), 25.0, 25.0)
    ideal = _share_past_sideslip(full_information_bound(BOOK_C_N_BETA), 25.0, 25.0)
    assert 0.45 < realistic < 0.75 and ideal < 0.2, (ideal, realistic)
