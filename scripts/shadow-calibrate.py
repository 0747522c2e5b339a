#!/usr/bin/env python3
"""The shadow's detection thresholds from nominal runs (docs/shadow.md, issue 18).

Runs a nominal scenario N times (seeds 1..N) with `remedi run --mirror` beside
`remedi shadow`, reads each residuals.csv and prints, per channel, the p99.9 and the
largest |residual| over the observed, settled rows (mode 2), the worst seed's, and the
threshold k x p99.9 (k = 5; a floor where the channel is pure quantisation). Also prints
each seed's alarms: a nominal run must raise none.

The firmware residual (tau_fw_res_j1..7: the measured demand minus the firmware twin's) is
read over every row the twin compared (not nan, settling included: the drive test runs
there too). Running the board's own code on the board's own inputs, it is double rounding
(about 1e-14 N m); its threshold is the floor FW_FLOOR, not k x p99.9 (docs/shadow.md).

  scripts/shadow-calibrate.py [--remedi build/remedi] [--scenario scenarios/abdominal_exam.yaml]
                              [--seeds 10] [--out /tmp/shadow-calibration]
"""
import argparse, csv, json, math, os, re, subprocess, sys, time

K = 5.0
FW_FLOOR = 1e-3  # [N m] the drive test's threshold (docs/shadow.md: why a floor)

def pair(remedi, scenario, seed, out):
    os.makedirs(out, exist_ok=True)
    err = open(os.path.join(out, "shadow.err"), "w+")
    sh = subprocess.Popen([remedi, "shadow", "--listen", "udp://127.0.0.1:0", "--out",
                           os.path.join(out, "shadow"), "--scenario", scenario],
                          stderr=err)
    port = None
    for _ in range(100):
        err.seek(0)
        m = re.search(r"listening on port (\d+)", err.read())
        if m:
            port = m.group(1)
            break
        time.sleep(0.05)
    if port is None:
        sh.kill()
        sys.exit("remedi shadow did not start")
    subprocess.run([remedi, "run", scenario, "--out", os.path.join(out, "run"), "--quiet",
                    "--no-report", "--seed", str(seed), "--mirror", "udp://127.0.0.1:" + port],
                   check=False)
    sh.wait(timeout=60)
    return json.load(open(os.path.join(out, "shadow", "shadow.json")))

def stats(path):
    chans = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            for k, v in row.items():
                if k.startswith("tau_fw_res_j") and v not in ("nan", "-nan"):
                    chans.setdefault(k, []).append(abs(float(v)))
            if row["mode"] != "2":
                continue
            for k, v in row.items():
                if re.match(r"(eq|etau|fric)\d$", k) or (k.startswith("eft_") and v != "nan"):
                    chans.setdefault(k, []).append(abs(float(v)))
    out = {}
    for k, v in chans.items():
        v.sort()
        out[k] = (v[min(len(v) - 1, int(0.999 * len(v)))], v[-1])
    return out

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--remedi", default="build/remedi")
    ap.add_argument("--scenario", default="scenarios/abdominal_exam.yaml")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--out", default="/tmp/shadow-calibration")
    a = ap.parse_args()
    worst = {}
    total_alarms = 0
    for seed in range(1, a.seeds + 1):
        j = pair(a.remedi, a.scenario, seed, os.path.join(a.out, "seed%d" % seed))
        s = stats(os.path.join(a.out, "seed%d" % seed, "shadow", "residuals.csv"))
        total_alarms += len(j["alarms"])
        print("seed %d: %d alarm(s) %s, observed %d ticks, firmware compared %d (%d syncs)" %
              (seed, len(j["alarms"]), [(x["kind"], x["t"]) for x in j["alarms"]],
               j["ticks_observed"], j["firmware_twin"]["compared_ticks"],
               j["firmware_twin"]["syncs"]))
        for k, (p, m) in s.items():
            w = worst.setdefault(k, [0.0, 0.0, 0])
            if p > w[0]:
                w[0], w[2] = p, seed
            w[1] = max(w[1], m)
    print("\nchannel  p99.9(worst seed)  max  threshold=%g x p99.9 (tau_fw: at least %g)" %
          (K, FW_FLOOR))
    for k in sorted(worst, key=lambda x: (re.sub(r"\d", "", x), x)):
        p, m, seed = worst[k]
        thr = max(K * p, FW_FLOOR) if k.startswith("tau_fw") else K * p
        print("%-8s %.4g (seed %d)  %.4g  %.4g" % (k, p, seed, m, thr))
    print("\nalarms over %d nominal seeds: %d" % (a.seeds, total_alarms))
    return 0 if total_alarms == 0 else 1

if __name__ == "__main__":
    sys.exit(main())
