# Shared by the sweep test scripts: checks that count, and JSON by grep
# (cJSON_Print writes one key per line), so no jq is needed.
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
expect() { # description command...
    local what="$1"; shift
    if "$@"; then ok; else bad "$what"; fi
}
# json_num FILE KEY: the first number under "KEY":
json_num() { grep -m1 -E "\"$2\":" "$1" | sed -E 's/.*:[[:space:]]*([^,]*),?$/\1/'; }
# run_field FILE RUN KEY: KEY of the run named RUN in a sweep.json
run_field() {
    awk -v run="$2" -v key="\"$3\":" '
        $1 == "\"name\":" { gsub(/[",]/, "", $2); cur = $2 }
        cur == run && $1 == key { $1 = ""; sub(/^ +/, ""); gsub(/^"|",?$|,$/, ""); print; exit }' "$1"
}
finish() {
    echo "$pass checks passed, $fail failed"
    [ "$fail" -eq 0 ]
}
