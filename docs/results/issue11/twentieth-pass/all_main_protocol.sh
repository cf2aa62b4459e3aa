#!/bin/bash
# Every main-protocol run pooled, the nineteenth pass's sets with this pass's fresh seeds added:
# harvest 20-22 (r34b) and 23-25 (r35h), wipe 20-22 (r35w): harvest 22 runs, wipe 22 runs.
# Usage (from the repository root): docs/results/issue11/twentieth-pass/all_main_protocol.sh \
#   [drc-experiment] > docs/results/issue11/twentieth-pass/all_main_protocol.txt
EXTRA_HARVEST="r34b-harvest-defaults-baseline-s20 r34b-harvest-defaults-baseline-s21
  r34b-harvest-defaults-baseline-s22 r35h-harvest-defaults-s23 r35h-harvest-defaults-s24
  r35h-harvest-defaults-s25" \
EXTRA_WIPE="r35w-wipe-defaults-s20 r35w-wipe-defaults-s21 r35w-wipe-defaults-s22" \
  exec "$(dirname "$0")/../nineteenth-pass/all_main_protocol.sh" "$@"
