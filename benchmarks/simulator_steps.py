"""Simulator.step calls per second through the Python binding (figures, not assertions).

Run: .venv/bin/python benchmarks/simulator_steps.py
Each model is stepped in calm air and the 6-DoF also in light turbulence; the 6-DoF run
restarts every 2000 steps so the open-loop flight stays inside the envelope.
"""

import time

import zagi

STATES = {
    "six_dof": {"pn": 0, "pe": 0, "pd": -100, "u": 13, "v": 0, "w": 1.5,
                "phi": 0, "theta": 0.1, "psi": 0, "p": 0, "q": 0, "r": 0},
    "point_mass_2d": {"x": 0, "y": 0, "v": 12, "psi": 0},
    "coordinated_2d": {"x": 0, "y": 0, "phi": 0.1, "psi": 0, "v": 12},
    "point_mass_3d": {"x": 0, "y": 0, "z": -100, "phi": 0, "gamma": 0, "psi": 0, "v": 12},
}
CONTROLS = {
    "six_dof": {"delta_e": -0.3, "delta_a": 0.0, "delta_t": 0.5},
    "point_mass_2d": {"a_lon": 0.0, "a_lat": 0.5},
    "coordinated_2d": {"u1": 0.0, "u2": 0.0},
    "point_mass_3d": {"thrust": 2.0, "roll_rate": 0.0, "c_l": 0.6},
}


def steps_per_second(model: str, wind: "zagi.Wind | None", n: int = 200_000) -> float:
    sim = zagi.Simulator(model=model, wind=wind, seed=0)
    state, controls = STATES[model], CONTROLS[model]
    sim.reset(state)
    start = time.perf_counter()
    for i in range(n):
        if i % 2000 == 0:
            sim.reset(state)
        sim.step(controls)
    return n / (time.perf_counter() - start)


def main() -> None:
    rows = [(m, "calm", steps_per_second(m, None)) for m in STATES]
    rows.append(("six_dof", "light turbulence", steps_per_second("six_dof", zagi.Wind(turbulence="light"))))
    print(f"{'model':<16} {'air':<18} {'steps/s':>12} {'µs/step':>9}")
    for model, air, rate in rows:
        print(f"{model:<16} {air:<18} {rate:>12,.0f} {1e6 / rate:>9.2f}")


if __name__ == "__main__":
    main()
