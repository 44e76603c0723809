#!/usr/bin/env bash
# The house style and static checks (Debian 12's clang-format 14 and clang-tidy 14; CI runs this).
#   scripts/lint.sh [--fix] [--tidy-all] [BUILD_DIR]
# clang-format: every C++ file must be formatted as .clang-format says (--fix applies it).
# clang-tidy (.clang-tidy: checks that find bugs) needs BUILD_DIR's compile_commands.json (default
# build/ci). It runs on formats/ and support/ by default: the contract and the shared base, a few
# minutes on 2 cores (GCC-only warning flags of the compile database are not clang-tidy's business:
# -Wno-unknown-warning-option); --tidy-all checks every library and program source (about half an hour).
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0 all=0 build=build/ci
for a in "$@"; do
  case "$a" in
    --fix) fix=1 ;;
    --tidy-all) all=1 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) build="$a" ;;
  esac
done
mapfile -t sources < <(git ls-files '*.cpp' '*.hpp')
if ((fix)); then
  clang-format -i "${sources[@]}"
  echo "lint: formatted ${#sources[@]} files"
else
  clang-format --dry-run --Werror "${sources[@]}"
  echo "lint: ${#sources[@]} files formatted as .clang-format says"
fi
[[ -f "$build/compile_commands.json" ]] || { echo "lint: $build/compile_commands.json missing (configure first)"; exit 2; }
if ((all)); then
  mapfile -t tidy < <(git ls-files 'formats/src/*.cpp' 'support/src/*.cpp' 'sim/src/*.cpp' 'analyze/src/*.cpp')
else
  mapfile -t tidy < <(git ls-files 'formats/src/*.cpp' 'support/src/*.cpp')
fi
out=$(printf '%s\n' "${tidy[@]}" | xargs -P 2 -n 4 clang-tidy -p "$build" --quiet --extra-arg=-Wno-unknown-warning-option 2>/dev/null || true)
if grep -qE '(warning|error):' <<<"$out"; then
  echo "$out"
  echo "lint: clang-tidy found the problems above"
  exit 1
fi
echo "lint: clang-tidy clean on ${#tidy[@]} files"
