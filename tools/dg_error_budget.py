#!/usr/bin/env python3
"""The DG check-point error of a simulated mission taken apart with dgsim's truth (issue 13,
must-show 2; docs/accuracy.md "Direct georeferencing"): the mission is georeferenced again with
one error source at a time replaced by the truth, and verified on the same check points.

  tools/dg_error_budget.py BIN_DIR MISSION_DIR CALIBRATION.toml [OUT_DIR]

MISSION_DIR is a flight directory of tools/demo.sh (out/demo/mission: sim/, pos.csv at the full
rate, image_events.csv) or of tests/dg/dg_chain.sh. Rows (each `dgkit georef` + `dgkit verify`,
floor = the true EOPs):
  as flown        the POS and CALIBRATION
  true calib      the POS and the true mounting (truth/imu.toml, triad frame) and Δt
  POS position    true attitude + the POS position, true calibration: the POS position error alone
  POS attitude    true position + the POS attitude, true calibration: the POS attitude error alone
  calibration     the true trajectory and CALIBRATION: the calibration (and its Δt) alone
  calib lever+dt  the true trajectory and CALIBRATION with the true boresight: its lever arm and Δt
  truth           the true trajectory and calibration: must equal the floor (checks the method)
The true trajectory is truth/trajectory.csv (body frame b) turned into the accelerometer triad
frame s the POS is in (R_n_s = R_n_b·R_a_bᵀ), interpolated at the POS's sample times. Also printed:
the POS attitude error (s frame, about its x, y, z axes ≈ roll, pitch, yaw) at the exposures.
"""
import json
import math
import os
import re
import subprocess
import sys

sys.dont_write_bytecode = True  # no tools/__pycache__ in the tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calib_error_budget as cb  # noqa: E402 (the shared frame helpers)


def rpy_from(R):  # R = Rz(y)·Ry(p)·Rx(r), degrees
    p = -math.asin(max(-1.0, min(1.0, R[2][0])))
    r = math.atan2(R[2][1], R[2][2])
    y = math.atan2(R[1][0], R[0][0])
    return [math.degrees(v) for v in (r, p, y)]


def main():
    bin_dir, mdir, cal = sys.argv[1], sys.argv[2], sys.argv[3]
    out = sys.argv[4] if len(sys.argv) > 4 else os.path.join(mdir, "dg_budget")
    os.makedirs(out, exist_ok=True)
    dgkit = os.path.join(bin_dir, "ground/dgkit")
    sim = os.path.join(mdir, "sim")
    im = open(os.path.join(sim, "truth/imu.toml")).read()
    R_a_b = cb.mat(im, "R_a_b")
    mounting = open(os.path.join(sim, "truth/mounting.toml")).read()
    dt_true = float(re.search(r"exposure_delay_s = (.*)", mounting).group(1))
    true_cal = os.path.join(out, "true_cal.toml")
    cov = ", ".join("1e-12" if i // 7 == i % 7 else "0" for i in range(49))
    with open(true_cal, "w") as f:
        f.write('method = "nominal"\nflight = "truth/imu.toml (triad frame)"\nimages_used = 0\n'
                'mount = "nadir"\nr_b_cam_m = %s\nboresight_deg = %s\ndt_s = %.17g\n'
                'dt_estimated = true\ncovariance = [%s]\n' % (
                    re.search(r"^camera_lever_arm_accel_triad_m = (.*)$", im, re.M).group(1),
                    re.search(r"^boresight_accel_triad_deg = (.*)$", im, re.M).group(1),
                    dt_true, cov))
    # CALIBRATION with the true boresight: its lever arm and Δt alone.
    cal_text = open(cal).read()
    cal_bore = os.path.join(out, "cal_true_boresight.toml")
    with open(cal_bore, "w") as f:
        f.write(re.sub(r"^boresight_deg = .*$", "boresight_deg = " + re.search(
            r"^boresight_accel_triad_deg = (.*)$", im, re.M).group(1), cal_text, flags=re.M))
    # The POS samples, and the truth at their times in the triad frame.
    pos_rows = cb.read_rows(os.path.join(mdir, "pos.csv"))
    traj = cb.Series(cb.read_rows(os.path.join(sim, "truth/trajectory.csv")), "t_gps_s",
                     ["lat_deg", "lon_deg", "h_m", "vn_mps", "ve_mps", "vd_mps", "roll_deg",
                      "pitch_deg", "yaw_deg"])
    t_lo, t_hi = traj.t[0], traj.t[-1]
    cols = ["t_gps_s", "lat_deg", "lon_deg", "h_m", "vn_mps", "ve_mps", "vd_mps", "roll_deg",
            "pitch_deg", "yaw_deg", "sd_n_m", "sd_e_m", "sd_d_m", "sd_roll_deg", "sd_pitch_deg",
            "sd_yaw_deg"]
    files = {k: open(os.path.join(out, "pos_%s.csv" % k), "w")
             for k in ("posposition", "posattitude", "truth")}
    for f in files.values():
        f.write(",".join(cols) + "\n")
    for r in pos_rows:
        t = float(r["t_gps_s"])
        if not t_lo <= t <= t_hi:
            continue
        R = cb.mul(cb.r_n_b(*(traj.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg"))),
                   cb.tr(R_a_b))
        att_true = rpy_from(R)
        pos_true = [traj.at(t, k) for k in ("lat_deg", "lon_deg", "h_m", "vn_mps", "ve_mps",
                                            "vd_mps")]
        pos_pos = [float(r[k]) for k in cols[1:7]]
        att_pos = [float(r[k]) for k in cols[7:10]]
        sd = [r[k] for k in cols[10:]]
        for k, (p, a) in (("posposition", (pos_pos, att_true)), ("posattitude", (pos_true, att_pos)),
                          ("truth", (pos_true, att_true))):
            files[k].write("%s,%.12f,%.12f,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%s\n" % (
                r["t_gps_s"], *p, *a, ",".join(sd)))
    for f in files.values():
        f.close()
    true_eops = os.path.join(out, "true_eops.csv")
    with open(true_eops, "w") as f:
        f.write("image_id,x_m,y_m,z_m,omega_deg,phi_deg,kappa_deg\n")
        for e in cb.read_rows(os.path.join(sim, "truth/eops.csv")):
            f.write(",".join(e[k] for k in ("image_id", "e_m", "n_m", "u_m", "omega_deg",
                                             "phi_deg", "kappa_deg")) + "\n")
    runs = [("as flown", os.path.join(mdir, "pos.bin"), cal),
            ("true calib", os.path.join(mdir, "pos.bin"), true_cal),
            ("POS position", os.path.join(out, "pos_posposition.csv"), true_cal),
            ("POS attitude", os.path.join(out, "pos_posattitude.csv"), true_cal),
            ("calibration", os.path.join(out, "pos_truth.csv"), cal),
            ("calib lever+dt", os.path.join(out, "pos_truth.csv"), cal_bore),
            ("truth", os.path.join(out, "pos_truth.csv"), true_cal)]
    print("| run | POS | calibration | E | N | U | 2D | 3D RMS (m) |")
    print("|---|---|---|---|---|---|---|---|")
    floor = None
    for name, pos, c in runs:
        d = os.path.join(out, name.replace(" ", "_"))
        subprocess.run([dgkit, "georef", "--pos", pos, "--image-events",
                        os.path.join(mdir, "image_events.csv"), "--calibration", c, "--frame",
                        os.path.join(sim, "photo/frame.toml"), "--camera",
                        os.path.join(sim, "photo/camera.toml"), "-o", d], check=True,
                       stdout=subprocess.DEVNULL)
        subprocess.run([dgkit, "verify", os.path.join(d, "eops.csv"), "--camera",
                        os.path.join(sim, "photo/camera.toml"), "--measurements",
                        os.path.join(sim, "photo/measurements.csv"), "--points",
                        os.path.join(sim, "photo/points.csv"), "--floor-eops", true_eops,
                        "--json", os.path.join(d, "verify.json")], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        v = json.load(open(os.path.join(d, "verify.json")))
        floor = v["floor"]
        print("| %s | %s | %s | %.4f | %.4f | %.4f | %.4f | %.4f |" % (
            name, os.path.basename(pos), os.path.basename(c), v["rms_e_m"], v["rms_n_m"],
            v["rms_u_m"], v["rms_2d_m"], v["rms_3d_m"]))
    print("| floor (true EOPs) | | | %.4f | %.4f | %.4f | %.4f | %.4f |" % (
        floor["rms_e_m"], floor["rms_n_m"], floor["rms_u_m"], floor["rms_2d_m"],
        floor["rms_3d_m"]))
    # The POS attitude error at the exposures, s frame.
    pos = cb.Series(pos_rows, "t_gps_s", ["roll_deg", "pitch_deg", "yaw_deg", "sd_roll_deg",
                                          "sd_pitch_deg", "sd_yaw_deg"])
    errs, sds = [], []
    for e in cb.read_rows(os.path.join(sim, "truth/eops.csv")):
        t = float(e["t_exposure_gps_s"])
        Rt = cb.mul(cb.r_n_b(*(traj.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg"))),
                    cb.tr(R_a_b))
        Rp = cb.r_n_b(*(pos.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg")))
        errs.append([math.degrees(v) for v in cb.log_so3(cb.mul(cb.tr(Rt), Rp))])
        sds.append([pos.at(t, k) for k in ("sd_roll_deg", "sd_pitch_deg", "sd_yaw_deg")])
    n = len(errs)
    for i, name in enumerate(("x (roll)", "y (pitch)", "z (yaw)")):
        mean = sum(e[i] for e in errs) / n
        rms = math.sqrt(sum(e[i] ** 2 for e in errs) / n)
        sd = math.sqrt(sum(s[i] ** 2 for s in sds) / n)
        print("POS attitude error about s-%-9s at the %d exposures: mean %+.4f deg, RMS %.4f deg, "
              "the POS's sd %.4f deg" % (name, n, mean, rms, sd))


if __name__ == "__main__":
    main()
