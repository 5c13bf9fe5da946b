#!/bin/sh
# cella_node's command line: --help, and the exit status and message for bad configurations
# and missing devices, for a run and for --check. $1: the cella_node binary; $2: a scratch
# folder. CELLA_EMULATOR (tx2): the qemu command line to run it with.
node="$1"; dir="$2"; mkdir -p "$dir"
fails=0
run() {  # run EXPECTED_STATUS EXPECTED_TEXT ARGS...
  want_status="$1"; want_text="$2"; shift 2
  # shellcheck disable=SC2086
  out=$($CELLA_EMULATOR "$node" "$@" 2>&1); status=$?
  if [ "$status" -ne "$want_status" ] || ! printf '%s' "$out" | grep -qF -- "$want_text"; then
    echo "FAIL: cella_node $*: status $status (want $want_status), output:"; echo "$out"
    echo "  wanted: $want_text"; fails=$((fails + 1))
  else
    echo "PASS: cella_node $* -> $status: $(printf '%s' "$out" | head -n 1)"
  fi
}
goal='[goal]
x = 5
y = 0
z = 2'
printf '[mavlink]\ndevice = %s/no-such-tty\n%s\n' "$dir" "$goal" > "$dir/missing-device.conf"
printf '[mavlink]\ndevice = /dev/null\n[vehicle]\nmax_speed = fast\n%s\n' "$goal" > "$dir/bad-value.conf"
printf '[mavlink]\ndevice = /dev/null\n[points]\nprot = 14660\n%s\n' "$goal" > "$dir/typo.conf"
printf '[mavlink]\ndevice = /dev/null\n%s\n' "$goal" > "$dir/not-a-tty.conf"
printf '[mavlink]\ndevice = /dev/ptmx\n[vehicle]\ntype = uav\n[can]\ninterface = vcan0\n%s\n' "$goal" > "$dir/uav-can.conf"

run 0 "usage: cella_node CONFIG_FILE" --help
run 2 "usage: cella_node CONFIG_FILE"
run 2 "no-such.conf: cannot open the configuration file" "$dir/no-such.conf"
run 2 "bad-value.conf:4: [vehicle] max_speed: 'fast' is not a number" "$dir/bad-value.conf"
run 2 "typo.conf:4: [points] prot: unknown key" "$dir/typo.conf"
run 2 "[can] interface: only a car (type = car) is driven over CAN" "$dir/uav-can.conf"
run 3 "[mavlink] device: $dir/no-such-tty: cannot open (No such file or directory)" "$dir/missing-device.conf"
run 3 "[mavlink] device: /dev/null: not a serial device (tty)" "$dir/not-a-tty.conf"
run 3 "missing-device.conf: [mavlink] device: $dir/no-such-tty: cannot open (No such file or directory)" --check "$dir/missing-device.conf"
run 2 "bad-value.conf:4: [vehicle] max_speed: 'fast' is not a number" --check "$dir/bad-value.conf"
run 2 "usage: cella_node CONFIG_FILE" --check
[ "$fails" -eq 0 ] && echo "all cella_node command-line checks passed"
exit "$fails"
