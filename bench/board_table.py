#!/usr/bin/python3
# The rendered-board table of docs/ACCURACY.md from a bench/rendered_mc.sh
# folder (CONFIG given, so that it holds board_rendered.txt): each camera
# intrinsic's RMS error against the truth, the rendered board's over its
# draws and autocal's over the recordings (settled samples, then with the
# moving arm's frames), with autocal's over the board's in brackets, and
# per kind the worst of those ratios. bench/rendered_mc.sh prints it at its end.
# Usage: bench/board_table.py OUT
import collections
import math
import sys

if len(sys.argv) != 2:
    sys.exit("usage: bench/board_table.py OUT  (a bench/rendered_mc.sh folder)")
out = sys.argv[1]
board, autocal = collections.defaultdict(list), collections.defaultdict(list)
try:
    # board_rendered.txt: "board_draw DRAW NAME ERROR"; errors.txt: "KIND SEED NAME ERROR STD".
    for line in open(out + "/board_rendered.txt"):
        fields = line.split()
        if len(fields) == 4 and fields[0] == "board_draw":
            board[fields[2]].append(float(fields[3]))
    for line in open(out + "/errors.txt"):
        kind, _, name, error, _ = line.split()
        autocal[kind, name].append(float(error))
except OSError as e:
    sys.exit(f"{out}: {e.strerror} ({e.filename}); run CONFIG=... bench/rendered_mc.sh DRAWS {out} first")

names = ["f", "aspect", "u_off", "v_off", "k1", "k2"]


def rms(x):
    return math.sqrt(sum(v * v for v in x) / len(x)) if x else float("nan")


print("| RMS error | " + " | ".join(names) + " |")
print("|---" * (len(names) + 1) + "|")
for camera in ("left", "right"):
    print(f"| board, {camera} ({len(board[camera + '.f'])} draws) | " +
          " | ".join(f"{rms(board[camera + '.' + n]):.2g}" for n in names) + " |")
worst = {}
for kind in ("settled", "motion"):
    for camera in ("left", "right"):
        cells = []
        for n in names:
            mine, theirs = rms(autocal[kind, camera + "." + n]), rms(board[camera + "." + n])
            cells.append(f"{mine:.2g} ({mine / theirs:.2f})")
            if mine / theirs > worst.get(kind, (0, ""))[0]:
                worst[kind] = (mine / theirs, camera + "." + n)
        print(f"| autocal {kind}, {camera} ({len(autocal[kind, camera + '.f'])} draws) | " + " | ".join(cells) + " |")
for kind, (ratio, name) in worst.items():
    print(f"== rendered board, {kind}: worst RMS error over the draws over the rendered board's: {ratio:.2f} ({name})")
