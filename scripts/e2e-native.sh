#!/usr/bin/env bash
# Native end-to-end test of the racer game under a virtual X display (Xvfb):
#  1. the command line: bad arguments refused before any window, --help, --list-cars/-tracks;
#  2. autopilot, a fixed number of frames: the game opens a window, draws real frames, drives,
#     and writes a report (target/e2e/native.json) and a screenshot (target/e2e/native.png);
#  3. a screenshot that cannot be written is an error;
#  4. keyboard: the Up key is held through xdotool; the player's car must drive off;
#  4b. the figure-8 (the mesh track with a bridge): the autopilot makes progress on it; its
#     hash goes to target/e2e/figure8.hash for the browser test to match;
#  5. every car on every track (autopilot, small window): each drives, and its state hash goes
#     to target/e2e/matrix.txt for the browser test to match;
#  6. the menu flow driven by keys: choose a car and no opponents, start, drive, pause, leave
#     to the menu (confirmed), quit (confirmed); the report and the settings file say so;
#  7. a replay: a run saves its replay, playing it back rebuilds the same race.
# Needs: xvfb-run, xdotool, GL (apt-get install -y xvfb xdotool libgl1-mesa-dri libx11-dev
# libxi-dev libgl1-mesa-dev), node (to read the JSON reports).
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${FRAMES:-420}
out=target/e2e
mkdir -p "$out"
cargo build --release -p racer
bin=target/release/racer
# The game's settings go to a folder of the test's own, never the user's.
export XDG_CONFIG_HOME="$PWD/$out/config"
rm -rf "$XDG_CONFIG_HOME"

# Reads a report and checks it; prints the state hash on success.
check() {
  node -e '
    const fs = require("fs");
    const [file, what, frames] = process.argv.slice(1);
    const r = JSON.parse(fs.readFileSync(file, "utf8"));
    const fail = [];
    const ok = (c, m) => { console.error((c ? "ok   " : "FAIL ") + what + ": " + m); if (!c) fail.push(m); };
    ok(r.frames === +frames, `${r.frames} frames`);
    ok(r.ticks === 2 * +frames, `${r.ticks} physics steps = 2 per frame`);
    ok(r.finite, "state finite");
    ok(r.screen_colors > 40, `frame has ${r.screen_colors} colours`);
    ok(r.screen_sky_fraction < 0.8, `sky covers ${r.screen_sky_fraction}`);
    // The grid starts 33 m before the line after a countdown; 7 s of autopilot drive 22.6 m.
    if (what === "autopilot") ok(r.player_distance > 15, `player drove ${r.player_distance} m along the track`);
    if (what === "keyboard") ok(r.player_max_speed > 5, `Up key drove the car to ${r.player_max_speed} m/s`);
    if (fail.length) process.exit(1);
    console.log(r.hash);
  ' "$@"
}

echo "== bad arguments are refused before any window opens"
if DISPLAY= "$bin" --frames nope 2>/dev/null; then
  echo "FAIL: --frames nope was accepted"
  exit 1
fi
if DISPLAY= "$bin" --car warp 2>"$out/car.log"; then
  echo "FAIL: --car warp was accepted"
  exit 1
fi
grep -q "^racer: \`--car warp\`: one of .*sport" "$out/car.log"
DISPLAY= "$bin" --help | grep -q '^usage: racer'
cars=$(DISPLAY= "$bin" --list-cars)
tracks=$(DISPLAY= "$bin" --list-tracks)
echo "$cars" | grep -qx sport
echo "$tracks" | grep -qx circuit
echo "cars: $(echo $cars); tracks: $(echo $tracks)"

echo "== native autopilot run ($FRAMES frames)"
xvfb-run -a -s "-screen 0 1280x720x24" \
  "$bin" --autopilot --frames "$FRAMES" --screenshot "$out/native.png" --report "$out/native.json" \
  2>"$out/native.log"
test -s "$out/native.png"
hash=$(check "$out/native.json" autopilot "$FRAMES")
echo "$hash" >"$out/native.hash"
echo "native state hash after $FRAMES frames: $hash"

echo "== a screenshot that cannot be written at the end: exit 1, one line, the old file kept"
# A 2 KiB file size limit (SIGXFSZ ignored, so the write fails with EFBIG): the report fits,
# the PNG does not.
echo old >"$out/full.png"
set +e
xvfb-run -a -s "-screen 0 1280x720x24" bash -c 'trap "" XFSZ; ulimit -f 4; exec "$1" --frames 5 --opponents 0 --screenshot "$2"' \
  _ "$bin" "$out/full.png" >/dev/null 2>"$out/full.log"
rc=$?
set -e
if [ $rc != 1 ] || grep -q panicked "$out/full.log" || ! grep -q "^racer: --screenshot .*cannot write" "$out/full.log" \
  || [ "$(cat "$out/full.png")" != old ] || ls -A "$out" | grep -q '\.tmp$'; then
  echo "FAIL: exit $rc; the old screenshot: $(head -c 20 "$out/full.png" | od -c | head -1)"
  cat "$out/full.log"
  exit 1
fi

echo "== native keyboard run"
rm -f "$out/keys.json"
xvfb-run -a -s "-screen 0 1280x720x24" bash -c '
  "$1" --frames "$2" --opponents 0 --report "$3" 2>/dev/null &
  pid=$!
  for _ in $(seq 100); do
    xdotool search --name "wallwheel racer" >/dev/null 2>&1 && break
    sleep 0.1
  done
  # No window manager: keys go to the window under the pointer.
  xdotool mousemove 640 360
  xdotool keydown Up
  wait $pid
  xdotool keyup Up
' _ "$bin" "$FRAMES" "$out/keys.json"
check "$out/keys.json" keyboard "$FRAMES" >/dev/null

echo "== the figure-8: the mesh track with a bridge loads, and the autopilot drives round it"
F8_FRAMES=${FIGURE8_FRAMES:-1200}
xvfb-run -a -s "-screen 0 640x360x24" "$bin" --autopilot --frames "$F8_FRAMES" --size 640x360 \
  --opponents 0 --track figure8 --report "$out/figure8.json" --screenshot "$out/figure8.png" \
  >/dev/null 2>"$out/figure8.log"
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const bad = [];
  if (r.track !== "figure8" || !r.finite) bad.push(`ran ${r.track}, finite ${r.finite}`);
  // 20 s of racing at 10 m/s or more (the upper pass over the bridge is 392 m on).
  if (r.player_distance < 200) bad.push(`drove only ${r.player_distance} m`);
  if (r.resets > 0) bad.push(`${r.resets} resets`);
  if (bad.length) { console.error(`FAIL figure8: ${bad.join(", ")}`); process.exit(1); }
  console.error(`ok   figure8: drove ${r.player_distance} m, physics ${r.physics_ms} ms a frame`);
  console.log(r.hash);
' "$out/figure8.json" >"$out/figure8.hash"

echo "== every car on every track"
MATRIX_FRAMES=${MATRIX_FRAMES:-360}
: >"$out/matrix.txt"
for track in $tracks; do
  for car in $cars; do
    r="$out/matrix-$car-$track.json"
    xvfb-run -a -s "-screen 0 640x360x24" "$bin" --autopilot --frames "$MATRIX_FRAMES" --size 640x360 \
      --opponents 1 --car "$car" --track "$track" --report "$r" --screenshot "$out/matrix-$car-$track.png" \
      >/dev/null 2>"$out/matrix.log"
    h=$(node -e '
      const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
      const [car, track] = process.argv.slice(2);
      const bad = [];
      if (r.car !== car || r.track !== track) bad.push(`ran ${r.car} on ${r.track}`);
      if (!r.finite) bad.push("state not finite");
      if (r.player_distance < 4) bad.push(`drove only ${r.player_distance} m`);
      if (r.screen_colors < 40) bad.push(`${r.screen_colors} colours`);
      if (r.resets > 0) bad.push(`${r.resets} resets`);
      if (bad.length) { console.error(`FAIL ${car} on ${track}: ${bad.join(", ")}`); process.exit(1); }
      console.error(`ok   ${car} on ${track}: ${r.player_distance.toFixed(1)} m, ${r.player_max_speed.toFixed(1)} m/s`);
      console.log(r.hash);
    ' "$r" "$car" "$track")
    echo "$car $track $h" >>"$out/matrix.txt"
  done
done

echo "== the menu flow, by keys"
rm -f "$out/menu.json"
# Right on the car row picks the car after the default one (sport), wrapping round.
second_car=$(echo "$cars" | awk 'NR == 1 { first = $0 } found { print; exit } $0 == "sport" { found = 1 } END { if (found && NR > 0) print first }' | head -n1)
xvfb-run -a -s "-screen 0 1280x720x24" bash -c '
  # The pointer in a corner, off the menu (it starts in the middle of the screen).
  xdotool mousemove 2 2
  # No multisampling: software GL draws four times faster without it.
  "$1" --msaa 1 --report "$2" >/dev/null 2>"$3" &
  pid=$!
  for _ in $(seq 100); do
    xdotool search --name "wallwheel racer" >/dev/null 2>&1 && break
    sleep 0.1
  done
  sleep 2
  k() { xdotool key --delay 80 "$@"; sleep 0.4; }
  # Start menu: "Start race" first; the car is the next row, the opponents two below it.
  k Down Right          # car: the next one
  k Down Down Left Left Left   # opponents: 3 -> 0
  k Up Up Up Return     # back to "Start race", start
  sleep 4.5             # the countdown
  xdotool keydown Up; sleep 3; xdotool keyup Up
  k n m                 # neither starts a new race
  k Escape              # pause
  k Down Down Down Down Return   # "Quit to menu": asks first, "Keep racing" is the default
  k Return              # keep racing: back on the pause menu
  k Down Down Down Down Return Down Return   # "Quit to menu", "Quit to menu"
  k Up Return Down Return        # the menu wraps to "Quit"; confirm
  for _ in $(seq 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
  kill $pid 2>/dev/null || true
' _ "$bin" "$out/menu.json" "$out/menu.log"
node -e '
  const fs = require("fs");
  const [file, car, settings, log] = process.argv.slice(1);
  const r = JSON.parse(fs.readFileSync(file, "utf8"));
  const s = fs.readFileSync(settings, "utf8");
  // The race in between, from its status lines (one a second): race, pause and confirm
  // screens up to the last one with physics steps. The quit confirmation at the end is over the
  // menu (0 steps, the showcase grid), and a status line falls on it or not by timing.
  const shown = fs.readFileSync(log, "utf8").split("\n")
    .filter((l) => l.startsWith("RACER_STATUS ")).map((l) => JSON.parse(l.slice(13)))
    .filter((x) => x.screen === "race" || x.screen === "pause" || x.screen === "confirm");
  const race = shown.slice(0, shown.map((x) => x.ticks > 0).lastIndexOf(true) + 1);
  const fail = [];
  const ok = (c, m) => { console.error((c ? "ok   " : "FAIL ") + "menu: " + m); if (!c) fail.push(m); };
  ok(r.screen === "confirm", `quit through its confirmation (on ${r.screen})`);
  ok(r.car === car, `the car chosen on the menu (${r.car})`);
  ok(s.includes(`car = ${car}`) && s.includes("opponents = 0"), "the choices were saved");
  ok(r.player_max_speed === 0 && r.ticks === 0, "back on the menu: the showcase grid, not a race");
  ok(race.length > 0 && race.every((x) => x.cars === 1 && x.car === car), "raced alone, in that car");
  ok(Math.max(...race.map((x) => x.player_max_speed)) > 5, "Up drove the car");
  ok(race.every((x, i) => i === 0 || x.ticks >= race[i - 1].ticks), "N and M did not start a new race");
  if (fail.length) process.exit(1);
' "$out/menu.json" "$second_car" "$XDG_CONFIG_HOME/wallwheel-racer/settings.txt" "$out/menu.log"

echo "== a replay rebuilds the race"
xvfb-run -a -s "-screen 0 640x360x24" "$bin" --autopilot --frames 600 --size 640x360 --opponents 2 \
  --save-replay "$out/race.replay" --report "$out/recorded.json" >/dev/null 2>&1
xvfb-run -a -s "-screen 0 640x360x24" "$bin" --replay "$out/race.replay" --frames 620 --size 640x360 \
  --report "$out/replayed.json" >/dev/null 2>&1
node -e '
  const fs = require("fs");
  const a = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
  const b = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
  const fail = [];
  const ok = (c, m) => { console.error((c ? "ok   " : "FAIL ") + "replay: " + m); if (!c) fail.push(m); };
  ok(b.screen === "replay" && b.replay_steps === a.ticks, `${b.replay_steps} steps played of ${a.ticks}`);
  ok(b.replay_match === true, "the replay ended in the recorded state");
  ok(b.hash === a.hash, `hash ${b.hash} = recorded ${a.hash}`);
  if (fail.length) process.exit(1);
' "$out/recorded.json" "$out/replayed.json"
echo "native e2e passed"
