// watchdog.js - the preview's resolution watchdog, as pure functions of a state and a clock.
//
// The seed's runtime rule instead of a fixed quality: a frame slower than 20 ms lowers the
// resolution scale by 0.05 (not below 0.65); 60 consecutive frames faster than 16.8 ms (the
// 60 Hz budget) raise it by 0.05 (not above 1). The device pixel ratio is capped at 1.25 on a
// desktop and 1.0 on a touch device. Nothing here reads a clock or the DOM, so it is tested
// against a fake clock (tests/preview/watchdog_test.html).
'use strict';

const UmbraWatchdog = (function () {
    const SLOW_MS = 20.0, FAST_MS = 16.8, FAST_RUN = 60;
    const STEP = 0.05, MIN_SCALE = 0.65, MAX_SCALE = 1.0;
    const DPR_DESKTOP = 1.25, DPR_TOUCH = 1.0;

    function create() {
        return { scale: MAX_SCALE, fast: 0, last: null };
    }

    // Scale steps are kept on the 0.05 grid (as twentieths) so that repeated steps do not drift.
    function snap(x) {
        return Math.round(x * 20) / 20;
    }

    // One frame of duration ms: returns the new state (the input is not changed).
    function frame(st, ms) {
        const s = { scale: st.scale, fast: st.fast, last: st.last };
        if (ms > SLOW_MS) {
            s.scale = Math.max(MIN_SCALE, snap(s.scale - STEP));
            s.fast = 0;
        } else if (ms < FAST_MS) {
            s.fast++;
            if (s.fast >= FAST_RUN) {
                s.scale = Math.min(MAX_SCALE, snap(s.scale + STEP));
                s.fast = 0;
            }
        } else {
            s.fast = 0; /* inside the band: neither slow nor fast, the run starts again */
        }
        return s;
    }

    // A frame seen at clock time now (ms): the duration is measured from the previous tick. The
    // first tick after a pause (last = null) has no duration and changes nothing.
    function tick(st, now) {
        if (st.last === null)
            return { scale: st.scale, fast: st.fast, last: now };
        const s = frame(st, now - st.last);
        s.last = now;
        return s;
    }

    // A pause (hidden tab, canvas off-screen): the gap is not a frame.
    function pause(st) {
        return { scale: st.scale, fast: st.fast, last: null };
    }

    function devicePixelRatio(dpr, touch) {
        const d = dpr > 0 ? dpr : 1.0;
        return Math.min(d, touch ? DPR_TOUCH : DPR_DESKTOP);
    }

    // Rendering runs only while the page is visible and the canvas on screen.
    function shouldRender(hidden, onScreen) {
        return !hidden && onScreen;
    }

    return { create, frame, tick, pause, devicePixelRatio, shouldRender,
             SLOW_MS, FAST_MS, FAST_RUN, STEP, MIN_SCALE, MAX_SCALE };
})();

if (typeof module !== 'undefined')
    module.exports = UmbraWatchdog;
