//! Integration tests of modlearn-show: the HTML viewer in a real headless
//! browser (Debian's `chromium`). They skip, with a message, where chromium
//! is not installed, unless `MODLEARN_REQUIRE_BROWSER=1` (CI), where they fail.

mod browser;
