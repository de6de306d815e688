//! Riccati solvers and LQR gains (being written).
