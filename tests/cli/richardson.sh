#!/usr/bin/env bash
# postproc/richardson.py on a manufactured sequence f(h) = 5 + h^2 (h = 0.1, 0.05, 0.025): the
# order must be 2 and the limit 5; a sequence whose differences change sign has no order.
# Usage: richardson.sh SOURCE_DIR
set -euo pipefail
tool="/usr/bin/python3 $1/postproc/richardson.py"
out=$($tool 5.01 5.0025 5.000625 2 5)
echo "$out"
[ "$out" = "order 2.00, extrapolated 5.0000 (+0.0 % against 5)" ] || { echo "unexpected: $out" >&2; exit 1; }
out=$($tool 1.0 0.9 0.95)
echo "$out"
case "$out" in *"no order"*) ;; *) echo "sign change not reported: $out" >&2; exit 1 ;; esac
if $tool 1 x 2 >/dev/null 2>&1; then echo "bad input accepted" >&2; exit 1; fi
echo "richardson.py: order, limit and sign change as expected"
