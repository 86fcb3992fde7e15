#!/usr/bin/env python3
"""Where a calibration flight's rigorous boresight and lever-arm errors come from (issue 13,
must-show 1; docs/accuracy.md "Calibration"): for each seed directory of tools/calib_seeds.sh,
the POS attitude and position error against dgsim's truth at the calibration images' exposure
times, and the bundle adjustment's EOP errors, as the boresight / lever-arm error each would cause
alone (first order, mean over the images), beside the rigorous estimate's error.

  tools/calib_error_budget.py OUT_DIR FIRST LAST
  tools/calib_error_budget.py --pos-errors OUT_DIR FIRST LAST   (the POS error process alone)

Frames: the POS body frame is the accelerometer triad frame s (tests/dgsim_triad_frame.hpp),
R_n_s_true = R_n_b_true · R_a_bᵀ (truth/imu.toml). With R_s_m_pos = R_s_m_true·Exp(φ_s) the
per-image boresight R_bore = R_mountᵀ·R_s_mᵀ·R_c_m moves by −R_mountᵀ·φ_s; with
R_c_m_ba = R_c_m_true·Exp(ψ_c) by +ψ_c (R_bore near identity: its ω φ κ move by the rotation
vector). A POS position error δr moves the lever arm by −R_s_mᵀ·δr, an EOP position error δC by
+R_s_mᵀ·δC. The rigorous adjustment weights the images and couples Δt with the along-track lever
arm, so the columns are a decomposition to compare, not an identity.
"""
import bisect
import csv
import math
import os
import re
import sys


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def mv(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def log_so3(R):
    c = max(-1.0, min(1.0, (R[0][0] + R[1][1] + R[2][2] - 1) / 2))
    th = math.acos(c)
    k = 0.5 if th < 1e-12 else th / (2 * math.sin(th))
    return [k * (R[2][1] - R[1][2]), k * (R[0][2] - R[2][0]), k * (R[1][0] - R[0][1])]


def r_n_b(roll_deg, pitch_deg, yaw_deg):  # b -> NED, Rz(yaw)·Ry(pitch)·Rx(roll)
    r, p, y = (math.radians(v) for v in (roll_deg, pitch_deg, yaw_deg))
    return mul(rz(y), mul(ry(p), rx(r)))


def r_c_m(opk_deg):  # Rx(ω)·Ry(φ)·Rz(κ), c -> m
    o, p, k = (math.radians(v) for v in opk_deg)
    return mul(rx(o), mul(ry(p), rz(k)))


R_MOUNT = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]  # rot::NadirMountRcb (c -> b)
R_ENU_NED = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]  # rot::RNedToEnu
A_E = 6378137.0
E2 = 6.69437999014e-3


def ned_offset(lat0, lon0, h0, lat, lon, h):  # small offsets, metres (N, E, D)
    la = math.radians(lat0)
    rn = A_E / math.sqrt(1 - E2 * math.sin(la) ** 2)
    rm = rn * (1 - E2) / (1 - E2 * math.sin(la) ** 2)
    return [math.radians(lat - lat0) * (rm + h0),
            math.radians(lon - lon0) * (rn + h0) * math.cos(la), -(h - h0)]


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def vec(text, key):
    return [float(v) for v in re.search(r"^%s = \[(.*)\]" % re.escape(key), text, re.M)
            .group(1).split(",")]


def mat(text, key):
    body = re.search(r"^%s = \[\[(.*)\]\]" % re.escape(key), text, re.M).group(1)
    return [[float(v) for v in row.split(",")] for row in body.split("], [")]


class Series:
    """Linear interpolation of named columns of a time-sorted CSV (angles unwrapped by the
    caller: only yaw wraps, and the neighbours of one exposure are 5-100 ms apart)."""

    def __init__(self, rows, tkey, keys):
        self.t = [float(r[tkey]) for r in rows]
        self.v = {k: [float(r[k]) for r in rows] for k in keys}

    def at(self, t, k):
        i = max(1, min(len(self.t) - 1, bisect.bisect_left(self.t, t)))
        t0, t1 = self.t[i - 1], self.t[i]
        a, b = self.v[k][i - 1], self.v[k][i]
        if k.startswith("yaw") and abs(b - a) > 180:
            b += -360 if b > a else 360
        return a + (b - a) * (t - t0) / (t1 - t0)


def seed_budget(d):
    im = open(os.path.join(d, "sim/truth/imu.toml")).read()
    R_a_b = mat(im, "R_a_b")
    bore_true = vec(im, "boresight_accel_triad_deg")
    lever_true = vec(im, "camera_lever_arm_accel_triad_m")
    mounting = open(os.path.join(d, "sim/truth/mounting.toml")).read()
    dt_true = float(re.search(r"exposure_delay_s = (.*)", mounting).group(1))
    traj = Series(read_rows(os.path.join(d, "sim/truth/trajectory.csv")), "t_gps_s",
                  ["lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "yaw_deg"])
    pos = Series(read_rows(os.path.join(d, "pos.csv")), "t_gps_s",
                 ["lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "yaw_deg",
                  "sd_roll_deg", "sd_pitch_deg", "sd_yaw_deg"])
    true_eop = {r["image_id"]: r for r in read_rows(os.path.join(d, "sim/truth/eops.csv"))}
    ba_eop = {r["image_id"]: r for r in read_rows(os.path.join(d, "ba/eops.csv"))}
    import json
    cal = json.load(open(os.path.join(d, "calibrate.json")))
    rig = cal["methods"]["rigorous"]
    used = set(ba_eop) - set(rig["outliers"])
    s_att_pos = [0.0] * 3
    s_att_eop = [0.0] * 3
    s_lev_pos = [0.0] * 3
    s_lev_eop = [0.0] * 3
    att_sd = [0.0] * 3
    n = 0
    for iid in sorted(used, key=lambda x: float(true_eop[x]["t_exposure_gps_s"])):
        te = true_eop[iid]
        t = float(te["t_exposure_gps_s"])
        Rt = mul(r_n_b(*(traj.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg"))),
                 tr(R_a_b))  # s -> NED
        Rp = r_n_b(*(pos.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg")))
        phi_s = log_so3(mul(tr(Rt), Rp))
        e_pos = [-v for v in mv(tr(R_MOUNT), phi_s)]
        Rct = r_c_m([float(te[k]) for k in ("omega_deg", "phi_deg", "kappa_deg")])
        b = ba_eop[iid]
        Rcb = r_c_m([float(b[k]) for k in ("omega_deg", "phi_deg", "kappa_deg")])
        psi_c = log_so3(mul(tr(Rct), Rcb))
        # Position: POS (IMU) error in NED, taken to s; EOP error in m (ENU near the site).
        dr_n = ned_offset(*(traj.at(t, k) for k in ("lat_deg", "lon_deg", "h_m")),
                          *(pos.at(t, k) for k in ("lat_deg", "lon_deg", "h_m")))
        dC_m = [float(b[k]) - float(te[k2]) for k, k2 in (("x_m", "e_m"), ("y_m", "n_m"),
                                                            ("z_m", "u_m"))]
        dC_n = mv(tr(R_ENU_NED), dC_m)
        Rt_s_n = tr(Rt)
        for k in range(3):
            s_att_pos[k] += e_pos[k]
            s_att_eop[k] += psi_c[k]
            att_sd[k] += [pos.at(t, "sd_roll_deg"), pos.at(t, "sd_pitch_deg"),
                          pos.at(t, "sd_yaw_deg")][k]
        lp = mv(Rt_s_n, dr_n)
        le = mv(Rt_s_n, dC_n)
        for k in range(3):
            s_lev_pos[k] -= lp[k]
            s_lev_eop[k] += le[k]
        n += 1
    deg = 180 / math.pi
    est_b = [a - b for a, b in zip(rig["boresight_deg"], bore_true)]
    est_l = [a - b for a, b in zip(rig["lever_arm_b_m"], lever_true)]
    return {
        "n": n,
        "bore_pos": [v / n * deg for v in s_att_pos],
        "bore_eop": [v / n * deg for v in s_att_eop],
        "bore_est": est_b,
        "bore_sd": rig["sd_boresight_deg"],
        "pos_att_sd": [v / n for v in att_sd],
        "lev_pos": [v / n for v in s_lev_pos],
        "lev_eop": [v / n for v in s_lev_eop],
        "lev_est": est_l,
        "dt_err": rig["dt_s"] - dt_true,
    }


def pos_error_process(out, first, last):
    """The POS error process over the images' span at 1 Hz against the truth, pooled over the
    seeds: RMS against the POS's own σ, and the autocorrelation at a few lags (position N E D,
    attitude about the triad frame's x y z ≈ roll pitch yaw). What the calibration's covariance
    model (docs/calib.md §4.3) assumes about the POS, measured."""
    lags = [0, 1, 2, 5, 10, 20, 30, 60, 120]
    acc = [[0.0] * len(lags) for _ in range(6)]
    cnt = [0] * len(lags)
    sd2 = [0.0] * 6
    ns = 0
    sd_keys = ("sd_n_m", "sd_e_m", "sd_d_m", "sd_roll_deg", "sd_pitch_deg", "sd_yaw_deg")
    for seed in range(first, last + 1):
        d = os.path.join(out, "seed%d" % seed)
        if not os.path.exists(os.path.join(d, "pos.csv")):
            continue
        traj = Series(read_rows(os.path.join(d, "sim/truth/trajectory.csv")), "t_gps_s",
                      ["lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "yaw_deg"])
        ex = [float(r["t_exposure_gps_s"])
              for r in read_rows(os.path.join(d, "sim/truth/exposures.csv"))]
        R_a_b = mat(open(os.path.join(d, "sim/truth/imu.toml")).read(), "R_a_b")
        rows = read_rows(os.path.join(d, "pos.csv"))
        # 1 Hz: the first POS sample at or after each whole second of the span.
        picked, next_t = [], math.floor(ex[0])
        for r in rows:
            t = float(r["t_gps_s"])
            if ex[0] <= t <= ex[-1] and t >= next_t:
                picked.append(r)
                next_t = math.floor(t) + 1
        E = []
        for r in picked:
            t = float(r["t_gps_s"])
            dr = ned_offset(*(traj.at(t, k) for k in ("lat_deg", "lon_deg", "h_m")),
                            float(r["lat_deg"]), float(r["lon_deg"]), float(r["h_m"]))
            Rt = mul(r_n_b(*(traj.at(t, k) for k in ("roll_deg", "pitch_deg", "yaw_deg"))),
                     tr(R_a_b))
            Rp = r_n_b(float(r["roll_deg"]), float(r["pitch_deg"]), float(r["yaw_deg"]))
            E.append(dr + [math.degrees(v) for v in log_so3(mul(tr(Rt), Rp))])
            for k in range(6):
                sd2[k] += float(r[sd_keys[k]]) ** 2
            ns += 1
        for li, L in enumerate(lags):
            if len(E) <= L:
                continue
            for i in range(len(E) - L):
                for k in range(6):
                    acc[k][li] += E[i][k] * E[i + L][k]
            cnt[li] += len(E) - L
    if not ns:
        return
    print("POS error against the truth over the images' span, 1 Hz, seeds %d-%d (%d samples):" % (
        first, last, ns))
    print("  %-12s %8s %8s   autocorrelation at %s s" % ("", "RMS", "POS sd",
                                                       " / ".join(str(L) for L in lags[1:])))
    for k, name in enumerate(("N (m)", "E (m)", "D (m)", "x roll (deg)", "y pitch (deg)",
                              "z yaw (deg)")):
        c0 = acc[k][0] / cnt[0]
        print("  %-12s %8.4f %8.4f   %s" % (
            name, math.sqrt(c0), math.sqrt(sd2[k] / ns),
            " / ".join("%.2f" % (acc[k][li] / cnt[li] / c0) if cnt[li] else "-"
                       for li in range(1, len(lags)))))


def rtk_along_track(out, first, last):
    """The kinematic RTK fixes (kinematic.pos, Q = 1, ECEF) against dgsim's antenna truth on the
    lines (speed > 20 m/s): the mean along-track error, and its slope against the speed — a time
    lag δ of the solution shows as −v·δ, which a calibration takes into its Δt."""
    import datetime
    gps0 = datetime.datetime(1980, 1, 6)
    print("RTK fixes against the antenna truth on the lines (kinematic.pos, Q = 1):")
    for seed in range(first, last + 1):
        d = os.path.join(out, "seed%d" % seed)
        if not os.path.exists(os.path.join(d, "kinematic.pos")):
            continue
        rows = read_rows(os.path.join(d, "sim/truth/antenna.csv"))
        T = [float(r["t_gps_s"]) for r in rows]
        P = [[float(r[k]) for k in ("x_e_m", "y_e_m", "z_e_m")] for r in rows]
        X, Y = [], []
        for line in open(os.path.join(d, "kinematic.pos")):
            f = line.split()
            if line.startswith("%") or len(f) < 6 or f[5] != "1":
                continue
            t = (datetime.datetime.strptime(f[0] + " " + f[1], "%Y/%m/%d %H:%M:%S.%f") -
                 gps0).total_seconds()
            i = bisect.bisect_left(T, t)
            if i < 2 or i >= len(T) - 1:
                continue
            a = (t - T[i - 1]) / (T[i] - T[i - 1])
            pt = [P[i - 1][k] + (P[i][k] - P[i - 1][k]) * a for k in range(3)]
            v = [(P[i + 1][k] - P[i - 1][k]) / (T[i + 1] - T[i - 1]) for k in range(3)]
            sp = math.sqrt(sum(x * x for x in v))
            if sp < 20:
                continue
            X.append(sp)
            Y.append(sum((float(f[2 + k]) - pt[k]) * v[k] for k in range(3)) / sp)
        if len(X) < 3:
            continue
        mx, my = sum(X) / len(X), sum(Y) / len(Y)
        slope = (sum((x - mx) * (y - my) for x, y in zip(X, Y)) /
                 sum((x - mx) ** 2 for x in X))
        print("  seed %2d: along-track error mean %+.4f m at %.1f m/s (%+.3f ms), slope against "
              "the speed %+.3f ms, %d fixes" % (seed, my, mx, my / mx * 1e3, slope * 1e3, len(X)))


def main():
    if sys.argv[1] == "--pos-errors":
        pos_error_process(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
        rtk_along_track(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
        return
    out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    acc = {}
    print("seed | boresight error (deg) ω φ κ: rigorous | from POS attitude | from BA EOPs | "
          "lever arm error (mm) x y z: rigorous | from POS position | from BA EOPs")
    for seed in range(first, last + 1):
        d = os.path.join(out, "seed%d" % seed)
        if not os.path.exists(os.path.join(d, "calibrate.json")):
            continue
        b = seed_budget(d)
        f3 = lambda v, s=1.0, fmt="%+.4f": " ".join(fmt % (x * s) for x in v)
        print("%2d | %s | %s | %s | %s | %s | %s" % (
            seed, f3(b["bore_est"]), f3(b["bore_pos"]), f3(b["bore_eop"]),
            f3(b["lev_est"], 1e3, "%+5.1f"), f3(b["lev_pos"], 1e3, "%+5.1f"),
            f3(b["lev_eop"], 1e3, "%+5.1f")))
        for k, v in b.items():
            acc.setdefault(k, []).append(v)
    if not acc:
        return
    m = len(acc["n"])
    rms = lambda key, i: math.sqrt(sum(v[i] ** 2 for v in acc[key]) / m)
    print("RMS over %d seeds:" % m)
    for key, label, unit in (("bore_est", "boresight error, rigorous", "deg"),
                             ("bore_pos", "boresight error from the POS attitude", "deg"),
                             ("bore_eop", "boresight error from the BA EOPs", "deg"),
                             ("bore_sd", "rigorous sd of the boresight", "deg"),
                             ("pos_att_sd", "POS sd roll pitch yaw (its own, mean)", "deg"),
                             ("lev_est", "lever-arm error, rigorous", "m"),
                             ("lev_pos", "lever-arm error from the POS position", "m"),
                             ("lev_eop", "lever-arm error from the BA EOPs", "m")):
        print("  %-40s %s %s" % (label, " ".join("%.4f" % rms(key, i) for i in range(3)), unit))
    # Correlation of the rigorous boresight error with the POS-attitude prediction per angle.
    for i, name in enumerate(("omega", "phi", "kappa")):
        x = [v[i] for v in acc["bore_pos"]]
        y = [v[i] for v in acc["bore_est"]]
        z = [v[i] for v in acc["bore_eop"]]
        res = [a - b - c for a, b, c in zip(y, x, z)]
        print("  %-6s rigorous − (POS + EOP) rms %.4f deg; corr(rigorous, POS part) %+.2f" % (
            name, math.sqrt(sum(r * r for r in res) / m), corr(x, y)))


def corr(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    return sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else float("nan")


if __name__ == "__main__":
    main()
