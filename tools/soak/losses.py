#!/usr/bin/env python3
"""Soak losses (docs/robustness.md, "Soak"): what the log holds against what the simulated devices
sent, per source, and whether every loss lies in a fault's window.

  tools/soak/losses.py OUT_DIR      (the directory of tools/soak/soak.sh; needs info.json)

IMU: the ADIS16488 samples of sim/devices/imu_adis16488.bin (56 bytes each) against the imu_raw
records. PPS: the pps edges of sim/devices/gpio_edges.csv minus those the pps_lost faults removed
(the header's replay.faults) against the pps records. u-blox: the frames of sim/devices/ublox.ubx,
each at the arrival time of the chunk holding its last byte (ublox_chunks.csv), against the UBX
messages in the log; the frames arriving in an unplug window (and the second of re-configuration
after it) are the most the unplug may cost. Prints JSON; exit 1 when a loss is not explained by
a fault window.
"""
import bisect
import json
import os
import struct
import sys

out = sys.argv[1]
sim = os.path.join(out, "sim", "devices")
info = json.load(open(os.path.join(out, "info.json")))
sources = {s["source"]: s for s in info["last_status"]["sources"]}
faults = info["metadata"]["replay"].get("faults", [])
windows = [(f["from_mono_ns"], f["to_mono_ns"] + 1_000_000_000)
           for f in faults if f["kind"] == "gnss_unplug"]
result = {"ok": True}

# IMU
imu_sent = os.path.getsize(os.path.join(sim, "imu_adis16488.bin")) // 56
imu_logged = sources[1]["records"]
result["imu"] = {"sent": imu_sent, "logged": imu_logged, "lost": imu_sent - imu_logged}
result["ok"] &= imu_sent == imu_logged

# PPS (source 3 in replay: the first gpio line, "pps")
pps_sent = trigger_sent = hotshoe_sent = 0
with open(os.path.join(sim, "gpio_edges.csv"), "rb") as f:
    for line in f:
        if line.startswith(b"pps,"):
            pps_sent += 1
        elif line.startswith(b"trigger,"):
            trigger_sent += 1
        elif line.startswith(b"hotshoe,"):
            hotshoe_sent += 1
removed = sum(f.get("pps_edges_removed", 0) for f in faults)
pps_logged = sources[3]["records"]
result["pps"] = {"sent": pps_sent, "removed_by_faults": removed, "logged": pps_logged,
                 "lost": pps_sent - removed - pps_logged}
result["ok"] &= pps_sent - removed == pps_logged
# Camera trigger and hot-shoe lines (sources 4 and 5): no fault touches them.
for name, src, n in (("trigger", 4, trigger_sent), ("hotshoe", 5, hotshoe_sent)):
    result[name] = {"sent": n, "logged": sources[src]["records"], "lost": n - sources[src]["records"]}
    result["ok"] &= n == sources[src]["records"]

# u-blox frames
names = {(0x02, 0x15): "RXM-RAWX", (0x02, 0x13): "RXM-SFRBX", (0x01, 0x07): "NAV-PVT",
         (0x0D, 0x01): "TIM-TP", (0x0D, 0x03): "TIM-TM2", (0x02, 0x10): "RXM-RAW",
         (0x02, 0x11): "RXM-SFRB"}
chunk_end, chunk_t = [], []
with open(os.path.join(sim, "ublox_chunks.csv")) as f:
    next(f)
    for line in f:
        off, length, t = line.split(",")
        chunk_end.append(int(off) + int(length))
        chunk_t.append(int(t))
data = open(os.path.join(sim, "ublox.ubx"), "rb").read()
sent, in_window = {}, {}
i = 0
while i + 8 <= len(data):
    if data[i] != 0xB5 or data[i + 1] != 0x62:
        i += 1
        continue
    cls, mid, n = data[i + 2], data[i + 3], struct.unpack_from("<H", data, i + 4)[0]
    last = i + 6 + n + 2 - 1
    name = names.get((cls, mid), "%02X-%02X" % (cls, mid))
    t = chunk_t[bisect.bisect_right(chunk_end, last)]
    sent[name] = sent.get(name, 0) + 1
    if any(a <= t < b for a, b in windows):
        in_window[name] = in_window.get(name, 0) + 1
    i = last + 1
logged = info["ubx_messages"].get("2", {})
ubx = {}
for name, n in sorted(sent.items()):
    lost = n - logged.get(name, 0)
    ubx[name] = {"sent": n, "logged": logged.get(name, 0), "lost": lost,
                 "in_unplug_windows": in_window.get(name, 0)}
    result["ok"] &= 0 <= lost <= in_window.get(name, 0)
result["ubx"] = ubx
print(json.dumps(result, indent=1))
sys.exit(0 if result["ok"] else 1)
