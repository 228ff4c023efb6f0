#!/usr/bin/env bash
# On armhf only the matcher's NEON kernels (namespace stepguard::simd_kernels, in
# block_kernels_simd.cpp) may use NEON: all other code of the pipeline runs on cores
# without it, including the code that checks the CPU, and the rest of the file the kernels
# are compiled in. NEON shows as a q register or d16-d31, which VFPv3-D16 lacks.
#   baseline_has_no_neon.sh OBJDUMP ARCHIVE
set -euo pipefail
objdump=$1
archive=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
ar x "$archive"
# Operands only (objdump: address, encoding, mnemonic, operands, tab-separated), without
# the <symbol+offset> of a branch target or a comment; NEON and VFP mnemonics begin with v.
neon='(^|[[:space:],{])(q[0-9]+|d(1[6-9]|2[0-9]|3[01]))([],}[:space:]]|$)'
status=0
for o in *.o; do
  # Each NEON instruction, named by the function it is in.
  "$objdump" -d "$o" | awk -F '\t' -v re="$neon" '
    /^[0-9a-f]+ <.*>:$/ { fn = $0; sub(/^[0-9a-f]+ /, "", fn); next }
    NF >= 4 && $3 ~ /^v/ { ops = $4; sub(/[<;].*/, "", ops); if (ops ~ re) print fn }' | sort | uniq -c >"$o.neon"
  if grep -v '_ZN9stepguard12simd_kernels' "$o.neon" | grep -q .; then
    echo "$o: NEON outside the NEON kernels, in:"
    grep -v '_ZN9stepguard12simd_kernels' "$o.neon" | head -5
    status=1
  fi
done
kernels=$(awk '{ n += $1 } END { print n + 0 }' block_kernels_simd.cpp.o.neon)
echo "NEON instructions in the NEON kernels: $kernels"
if [ "$kernels" -eq 0 ]; then
  echo "the NEON kernels were not built for NEON"
  status=1
fi
exit "$status"
