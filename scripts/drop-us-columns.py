#!/usr/bin/env python3
"""The ultrasound image's log columns (us_coupled, us_view_<organ>; docs/ultrasound.md) come
after `fault` in scenarios that turn imaging on. Dropping them must give back the log of a
build without them, byte for byte (the image only reads the plant):

    scripts/drop-us-columns.py LOG.csv BASELINE.csv     exit 0 when equal, 1 when not
    scripts/drop-us-columns.py LOG.csv > OUT.csv        the log without the us_ columns
"""
import sys


def dropped(path):
    with open(path, "rb") as f:
        lines = f.read().split(b"\n")
    header = lines[0].split(b",")
    keep = [i for i, name in enumerate(header) if not name.startswith(b"us_")]
    if len(keep) == len(header):
        return b"\n".join(lines)
    if keep != list(range(len(keep))):
        sys.exit(f"{path}: the us_ columns are not the last ones")
    n = len(keep)
    return b"\n".join(b",".join(line.split(b",")[:n]) if line else line for line in lines)


def main():
    if len(sys.argv) == 2:
        sys.stdout.buffer.write(dropped(sys.argv[1]))
        return 0
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[2], "rb") as f:
        base = f.read()
    same = dropped(sys.argv[1]) == base
    print(f"{sys.argv[1]}: {'same' if same else 'DIFFERENT'} as {sys.argv[2]} without us_ columns")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
