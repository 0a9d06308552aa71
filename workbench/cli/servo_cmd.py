"""`workbench servo-sim`: the paper's point-feature servo simulation (Fig. 11/12)."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "servo-sim",
        help="the paper's point-feature servo simulation (Fig. 11/12): CSV and PNG plots",
        description="Translation-controller servo from t_init = (50, 100, 1500) mm towards the "
        "fruit at (250, 350, 2000) mm (paper section 3.2); writes DIR/servo.csv and plots.",
    )
    p.add_argument("--out", default="out/servo-sim", help="output directory (default %(default)s)")
    p.add_argument(
        "--law",
        choices=("eq19", "eq16"),
        default="eq19",
        help="eq19: K = 0.01 and w = exp(-d) (default); eq16: K = 1, w = 1",
    )
    p.add_argument("--kp1", type=float, default=None, help="k_pv1 (default 10, or 0.1 for eq16)")
    p.add_argument("--kd1", type=float, default=0.1, help="k_dv1 (default %(default)s)")
    p.add_argument("--kp2", type=float, default=1.0, help="k_pv2 (default %(default)s)")
    p.add_argument("--kd2", type=float, default=1.0, help="k_dv2 (default %(default)s)")
    p.add_argument("--scale", type=float, default=None, help="K (default: per law)")
    p.add_argument(
        "--gate-sigma",
        type=float,
        default=None,
        help="gate v_z by exp(-||e_v1|| / sigma) (px; default off, as the paper)",
    )
    p.add_argument(
        "--d-bar",
        type=float,
        default=0.2,
        help="picking depth d_bar (m; default R_min = d_min + r = %(default)s)",
    )
    p.add_argument("--max-speed", type=float, default=0.5, help="camera speed cap (m/s)")
    p.add_argument("--rate", type=float, default=30.0, help="control rate (Hz)")
    p.add_argument("--duration", type=float, default=15.0, help="simulated time (s)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import csv
    import io

    from workbench.fileio import check_output_dir, write_bytes, write_text
    from workbench.servo.controller import ControllerOptions
    from workbench.servo.simulate import HISTORY_COLUMNS, SimOptions, simulate

    kp1 = args.kp1 if args.kp1 is not None else (0.1 if args.law == "eq16" else 10.0)
    ctl = ControllerOptions(
        law=args.law,
        kp1=kp1,
        kd1=args.kd1,
        kp2=args.kp2,
        kd2=args.kd2,
        scale=args.scale,
        gate_sigma_px=args.gate_sigma,
        d_bar=args.d_bar,
        max_speed=args.max_speed,
    )
    opts = SimOptions(rate_hz=args.rate, duration_s=args.duration, controller=ctl)
    out = check_output_dir(args.out, "--out")  # before the simulation, not after it
    res = simulate(opts)

    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    w.writerow(HISTORY_COLUMNS)
    for row in res.history:
        w.writerow([f"{x:.6g}" for x in row])
    write_text(out / "servo.csv", buffer.getvalue(), "--out")

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from workbench.bench.common import figure_png
    from workbench.bench.servo import (
        plot_camera_path,
        plot_errors,
        plot_pixel_trajectory,
        plot_velocities,
    )

    label = f"{args.law}"
    plots = {
        "pixel_trajectory": lambda f: plot_pixel_trajectory(f, {label: res}),
        "camera_path": lambda f: plot_camera_path(f, {label: res}),
        "errors": lambda f: plot_errors(f, res),
        "velocities": lambda f: plot_velocities(f, res),
    }
    for name, fn in plots.items():
        fig = Figure(figsize=(8, 5), dpi=110)
        fn(fig)
        fig.tight_layout()
        write_bytes(out / f"{name}.png", figure_png(fig), "--out")

    def fmt(t):
        return "never" if t is None else f"{t:.2f} s"

    e_px = res.column("e_px")
    monotone = bool((e_px[1:] <= e_px[:-1]).all())
    print(
        f"servo-sim ({args.law}, K = {ctl.K:g}, kp1 = {kp1:g}, kd1 = {args.kd1:g}, "
        f"kp2 = {args.kp2:g}, kd2 = {args.kd2:g}, d_bar = {args.d_bar:g} m, "
        f"{args.rate:g} Hz)"
    )
    print(
        f"  initial pixel error  {e_px[0]:8.1f} px   depth error {res.column('e_depth')[0]:+.3f} m"
    )
    print(f"  centred (<= 1 px)    {fmt(res.centred_time_s):>9}   (paper: about 6 s)")
    print(f"  at depth (<= 2 mm)   {fmt(res.depth_time_s):>9}   (paper: about 10 s)")
    print(
        f"  pixel error never increases: {'yes' if monotone else 'NO'}; "
        f"depth overshoot {res.overshoot_m * 1e3:.2f} mm; peak speed {res.peak_speed_m_s:.3f} m/s"
    )
    print(f"  final: {res.final_error_px:.4f} px, {res.final_depth_error_m * 1e3:.3f} mm")
    print(f"  wrote {out / 'servo.csv'} and 4 PNG plots")
    ok = res.centred_time_s is not None and res.depth_time_s is not None
    return 0 if ok else 1
