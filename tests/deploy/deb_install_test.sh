#!/usr/bin/env bash
# Builds the Debian package from the build tree, installs it with dpkg, runs
# the installed services directly (no systemd PID 1 here) as the package's
# `locomem` user on loopback ports, checks them with the installed
# locomem-probe, then purges the package and checks nothing is left.
#   deb_install_test.sh BUILD_DIR SOURCE_DIR
# LOCOMEM_DEB=/path/to/locomem_<ver>_amd64.deb tests that package instead of
# building one (e.g. a package built by a release job). LOCOMEM_DEB_NO_BUILD=1
# packages the tree as it is (the installed targets must be built) instead of
# building all targets first (CI builds everything before the tests anyway).
# Exit 77 (ctest SKIP) unless root with dpkg and cpack available.
set -euo pipefail
BUILD=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to dpkg -i (run as root to exercise the .deb)"
command -v dpkg >/dev/null && command -v dpkg-deb >/dev/null || skip "dpkg is not available"
command -v cpack >/dev/null || skip "cpack is not available"
if dpkg-query -W -f='${Status}' locomem 2>/dev/null | grep -q "ok installed"; then
  skip "a locomem package is already installed here; refusing to replace it"
fi
for b in services/memory/locomem-memory services/probe/locomem-probe; do
  [ -x "$BUILD/$b" ] || skip "$BUILD/$b is not built"
done

WORK=$(mktemp -d /tmp/locomem-deb-test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if dpkg-query -W -f='${Status}' locomem 2>/dev/null | grep -q "installed"; then
    dpkg --purge locomem >/dev/null 2>&1 || true
  fi
  rm -rf "$WORK"
}
trap cleanup EXIT

if [ -n "${LOCOMEM_DEB:-}" ]; then
  deb=$LOCOMEM_DEB
  [ -f "$deb" ] || fail "LOCOMEM_DEB=$deb does not exist"
else
  echo "== cpack -G DEB"
  if [ "${LOCOMEM_DEB_NO_BUILD:-0}" != 1 ]; then
    cmake --build "$BUILD" >"$WORK/build.log" 2>&1 || { tail -30 "$WORK/build.log"; fail "build tree does not build"; }
  fi
  (cd "$WORK" && cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B "$WORK/pkg") >"$WORK/cpack.log" 2>&1 ||
    { cat "$WORK/cpack.log"; fail "cpack failed"; }
  version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$BUILD/CPackConfig.cmake")
  deb="$WORK/pkg/locomem_${version}_amd64.deb"
  [ -f "$deb" ] || { ls -la "$WORK/pkg"; fail "expected $deb"; }
fi
echo "package $(basename "$deb") ($(du -h "$deb" | cut -f1))"
has_prediction=0
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
# (here-strings, not pipes into grep -q: with pipefail an early grep exit
# would turn a match into a SIGPIPE failure)
if grep -qx ./usr/bin/locomem-prediction <<<"$contents"; then has_prediction=1; fi

echo "== package metadata"
depends=$(dpkg-deb -f "$deb" Depends)
depends_list=$(tr ',' '\n' <<<"$depends" | sed 's/^ *//; s/ .*//')
for p in $("$SRC/deploy/install-deps.sh" --list-runtime); do
  grep -qx "$p" <<<"$depends_list" || fail "Depends lacks runtime package $p: $depends"
done
for f in ./usr/bin/locomem-memory ./usr/bin/locomem-probe ./etc/locomem/memory.yaml ./etc/default/locomem \
         ./usr/lib/systemd/system/locomem-memory.service ./usr/lib/systemd/system/locomem-prediction.service \
         ./usr/share/doc/locomem/DEPLOYMENT.md ./usr/share/doc/locomem/SECURITY.md; do
  grep -qx "$f" <<<"$contents" || fail "package lacks $f"
done
if [ -x "$BUILD/services/prediction/locomem-prediction" ] && [ -z "${LOCOMEM_DEB:-}" ] && [ $has_prediction -eq 0 ]; then
  fail "package lacks locomem-prediction although it is built"
fi
dpkg-deb -e "$deb" "$WORK/control"
grep -qx /etc/locomem/memory.yaml "$WORK/control/conffiles" || fail "memory.yaml is not a conffile"
grep -qx /etc/default/locomem "$WORK/control/conffiles" || fail "/etc/default/locomem is not a conffile"

# Every shared library a binary links directly must come from a package the
# .deb depends on, or from one of their dependencies (checked with apt-cache).
closure="$WORK/closure.txt"
{ echo "$depends_list"
  # shellcheck disable=SC2046
  apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces \
    --no-enhances $(echo "$depends" | tr ',' ' ' | sed 's/([^)]*)//g') 2>/dev/null | sed -n 's/^ *\(Pre\)\?Depends: //p'
  echo libc6; echo libstdc++6; echo libgcc-s1
} | sed 's/:amd64$//; s/[<>]//g' | sort -u >"$closure"
dpkg-deb -x "$deb" "$WORK/root"
# ldd prints "name => /path (addr)" for ordinary libraries but "/path (addr)"
# for the dynamic loader (ld-linux-x86-64.so.2), so both forms are matched.
lib_path() {  # binary library-name
  # (awk reads all of ldd's output: an early exit would SIGPIPE ldd under pipefail)
  ldd "$1" | awk -v l="$2" '!found && $1 == l && $2 == "=>" {print $3; found = 1}
                           !found && $1 ~ /^\// && (n = split($1, p, "/")) && p[n] == l {print $1; found = 1}'
}
# dpkg -S only knows the path as the package recorded it; under usrmerge
# /lib, /lib64 and /usr/lib* are the same directories, and ldd may print a
# symlink (e.g. /lib64/ld-linux-x86-64.so.2 -> /lib/x86_64-linux-gnu/...).
owner() {  # path
  local real cand c pkg
  real=$(readlink -f "$1")
  for cand in "$1" "$real"; do
    for c in "$cand" "/usr${cand#/usr}" "${cand#/usr}"; do
      pkg=$(dpkg -S "$c" 2>/dev/null | sed -n '1s/:.*//p') || true
      [ -z "$pkg" ] || { echo "$pkg"; return 0; }
    done
  done
  return 0
}
declare -A lib_pkg=()
for bin in "$WORK"/root/usr/bin/*; do
  while read -r lib; do
    if [ -z "${lib_pkg[$lib]:-}" ]; then
      path=$(lib_path "$bin" "$lib")
      [ -n "$path" ] || fail "$(basename "$bin"): $lib not found by ldd"
      pkg=$(owner "$path")
      [ -n "$pkg" ] || fail "$(basename "$bin"): $lib ($path) belongs to no package"
      lib_pkg[$lib]=$pkg
    fi
    grep -qx "${lib_pkg[$lib]}" "$closure" ||
      fail "$(basename "$bin") needs $lib from ${lib_pkg[$lib]}, which the .deb's Depends do not bring"
  done < <(objdump -p "$bin" | awk '/NEEDED/ {print $2}')
done
echo "shared libraries of $(ls "$WORK"/root/usr/bin | wc -l) binaries come from: $(printf '%s\n' "${lib_pkg[@]}" | sort -u | tr '\n' ' ')"

echo "== dpkg -i"
dpkg -i "$deb" >"$WORK/dpkg.log" 2>&1 || { cat "$WORK/dpkg.log"; fail "dpkg -i failed"; }
getent passwd locomem >/dev/null || fail "postinst did not create the locomem user"
[ "$(stat -c %U:%a /var/lib/locomem)" = "locomem:750" ] || fail "/var/lib/locomem is $(stat -c %U:%a /var/lib/locomem)"
[ "$(stat -c %G:%a /etc/default/locomem)" = "locomem:640" ] || fail "/etc/default/locomem is $(stat -c %G:%a /etc/default/locomem)"
if command -v systemd-analyze >/dev/null; then
  units=(/usr/lib/systemd/system/locomem-memory.service)
  [ $has_prediction -eq 0 ] || units+=(/usr/lib/systemd/system/locomem-prediction.service)
  systemd-analyze verify "${units[@]}" || fail "systemd-analyze verify of the installed units"
fi

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_probe() {  # args...: retry the installed probe for up to 90 s
  for _ in $(seq 1 180); do
    if /usr/bin/locomem-probe "$@" --timeout 2 2>"$WORK/probe.err"; then cat "$WORK/probe.err"; return 0; fi
    sleep 0.5
  done
  cat "$WORK/probe.err"; return 1
}

# Runs an installed unit's ExecStart the way systemd would (no systemd PID 1
# here): as its User=, in its WorkingDirectory=, with only the variables of its
# EnvironmentFile= (plus the overrides given, which move the listeners to free
# loopback ports so the test never collides with a running instance).
unit_key() {  # unit-file key
  sed -n "s/^$2=//p" "$1" | tail -1
}
run_unit() {  # unit-name log-file VAR=value...
  local name=$1 unit=/usr/lib/systemd/system/$1.service log=$2
  shift 2
  local exec user dir envfile
  exec=$(unit_key "$unit" ExecStart)
  user=$(unit_key "$unit" User)
  dir=$(unit_key "$unit" WorkingDirectory)
  envfile=$(unit_key "$unit" EnvironmentFile)
  envfile=${envfile#-}
  [ -n "$exec" ] && [ -n "$user" ] || fail "$unit has no ExecStart/User"
  local -a envs=()
  if [ -n "$envfile" ] && [ -f "$envfile" ]; then
    # systemd's EnvironmentFile= syntax as used by the shipped file: KEY=value lines, # comments.
    while IFS= read -r line; do
      case "$line" in '' | '#'*) continue ;; *=*) envs+=("$line") ;; esac
    done <"$envfile"
  fi
  echo "$name: $exec (user $user, cwd ${dir:-/}, $(( ${#envs[@]} )) variables from ${envfile:-no env file})"
  # shellcheck disable=SC2086  # ExecStart is a plain word list in the shipped units
  (cd "${dir:-/}" && exec runuser -u "$user" -- env -i PATH=/usr/bin:/bin "${envs[@]}" "$@" $exec) >"$log" 2>&1 &
  pids+=($!)
}

echo "== run the installed services as their units do"
mem_port=$(free_port)
run_unit locomem-memory "$WORK/memory.log" "LOCOMEM_MEMORY_LISTEN=127.0.0.1:$mem_port"
wait_probe --addr "127.0.0.1:$mem_port" || { cat "$WORK/memory.log"; fail "installed locomem-memory never became SERVING"; }
db=$(sed -n 's/.*--db \([^ ]*\).*/\1/p' <<<"$(unit_key /usr/lib/systemd/system/locomem-memory.service ExecStart)")
[ -f "$db" ] || fail "memory service did not create its database $db"
[ "$(stat -c %U "$db")" = locomem ] || fail "database $db not owned by locomem"

if [ $has_prediction -eq 1 ]; then
  grpc_port=$(free_port)
  http_port=$(free_port)
  run_unit locomem-prediction "$WORK/prediction.log" "LOCOMEM_LISTEN=127.0.0.1:$grpc_port" \
    "LOCOMEM_HTTP_LISTEN=127.0.0.1:$http_port" "LOCOMEM_MEMORY=127.0.0.1:$mem_port"
  wait_probe --addr "127.0.0.1:$grpc_port" || { cat "$WORK/prediction.log"; fail "installed locomem-prediction never became SERVING"; }
  wait_probe --http "http://127.0.0.1:$http_port/readyz" || { cat "$WORK/prediction.log"; fail "/readyz never answered 2xx"; }
else
  echo "NOTE: locomem-prediction is not built yet; only the memory service was checked"
fi

for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
pids=()
if /usr/bin/locomem-probe --addr "127.0.0.1:$mem_port" --timeout 1 2>/dev/null; then fail "memory still serving after SIGTERM"; fi

echo "== dpkg --purge"
dpkg --purge locomem >"$WORK/purge.log" 2>&1 || { cat "$WORK/purge.log"; fail "dpkg --purge failed"; }
for f in /usr/bin/locomem-memory /usr/bin/locomem-probe /etc/locomem /etc/default/locomem /var/lib/locomem; do
  [ ! -e "$f" ] || fail "$f left after purge"
done
getent passwd locomem >/dev/null && fail "locomem user left after purge"
echo "deb_install_test: OK"
