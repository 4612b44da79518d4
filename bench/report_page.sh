#!/usr/bin/env bash
# The viewer outputs at size (issue 19): a torus of 2·NU·NU/2 faces (default NU 1024: 1,048,576
# faces) written as binary STL, run through `clean` twice, once writing only the JSON report and
# once also the HTML page (3D view) and the .vtp, then the page opened in headless Chromium with
# SwiftShader (software WebGL; a GPU browser is faster). Prints the job times, the file sizes,
# the faces the page shows, and the page's own time from navigation start to its first frame read
# back (data-ms), twice. No peer writes these files; the figure to compare is the job without them.
#   bash bench/report_page.sh [NU] [path/to/meshprep]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
nu="${1:-1024}"
meshprep="${2:-$root/build/service/meshprep}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 - "$nu" "$work/torus.stl" <<'EOF'
import math, struct, sys
nu = int(sys.argv[1]); nv = nu // 2
R, r = 4.0, 1.0
def P(i, j):
    u = 2 * math.pi * (i % nu) / nu; v = 2 * math.pi * (j % nv) / nv
    return ((R + r * math.cos(v)) * math.cos(u), (R + r * math.cos(v)) * math.sin(u), r * math.sin(v))
with open(sys.argv[2], 'wb') as f:
    f.write(b'\0' * 80); f.write(struct.pack('<I', 2 * nu * nv))
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = P(i, j), P(i + 1, j), P(i + 1, j + 1), P(i, j + 1)
            for t in ((a, b, c), (a, c, d)):
                f.write(struct.pack('<12fH', 0, 0, 0, *t[0], *t[1], *t[2], 0))
EOF
job() {  # name, extra outputs
  printf '{"version": 1, "name": "%s", "input": {"path": "torus.stl"}, "stages": [{"type": "clean"}], "output": {"report": "%s.report.json"%s}}\n' \
    "$1" "$1" "$2" > "$work/$1.json"
  local s e
  s=$(date +%s.%N)
  "$meshprep" run "$work/$1.json" > /dev/null 2>&1
  e=$(date +%s.%N)
  printf '  job %-6s %6.2f s\n' "$1" "$(echo "$e - $s" | bc)"
}
echo "torus of $((nu * nu)) faces"
job plain ""
job views ', "html": "views.html", "vtp": "views.vtp"'
job plain ""
job views ', "html": "views.html", "vtp": "views.vtp"'
echo "  page $(stat -c %s "$work/views.html") bytes, .vtp $(stat -c %s "$work/views.vtp") bytes"
grep -o 'Display copy: [0-9]* of the output[^ ]* [0-9]* faces\|All [0-9]* faces of the output' "$work/views.html" | head -1 | sed 's/^/  /'
if command -v chromium > /dev/null; then
  for k in 1 2; do
    s=$(date +%s.%N)
    ms=$(timeout 300 chromium --headless --no-sandbox --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader \
      --window-size=1200,1400 --user-data-dir="$work/profile" --dump-dom "file://$work/views.html" 2>/dev/null |
      grep -o 'data-ms="[0-9]*"' | grep -o '[0-9]*' || true)
    e=$(date +%s.%N)
    printf '  chromium: first frame %s ms after navigation start; process %.1f s\n' "${ms:-(none)}" "$(echo "$e - $s" | bc)"
  done
else
  echo "  chromium not installed: no page timing"
fi
