//! Integration tests of modlearn-show: the HTML viewer in a real headless
//! browser (Debian's `chromium`). Where chromium is not installed they are
//! reported as ignored, with the reason, in `cargo test`'s own summary;
//! with `MODLEARN_REQUIRE_BROWSER=1` (CI) they fail instead.
//!
//! Whether a test can run is only known when it runs, which the built-in
//! harness's `#[ignore]` cannot say, so this target has its own harness
//! (`harness = false`, libtest-mimic: the same flags, filters and output).

mod browser;

use libtest_mimic::{Arguments, Completion, Failed, Trial};
use std::path::Path;

/// A browser test: its name, and the test given the browser's path.
type BrowserTest = (&'static str, fn(&Path));

fn main() {
    let args = Arguments::from_args();
    let tests: [BrowserTest; 3] = [
        ("browser::viewer_draws_every_frame_of_a_real_episode", browser::viewer_draws_every_frame_of_a_real_episode),
        ("browser::viewer_draws_task_episodes", browser::viewer_draws_task_episodes),
        ("browser::viewer_stays_responsive_on_long_episodes", browser::viewer_stays_responsive_on_long_episodes),
    ];
    let trials = tests
        .into_iter()
        .map(|(name, test)| {
            Trial::ignorable_test(name, move || match browser::browser() {
                Some(exe) => {
                    test(&exe);
                    Ok(Completion::Completed)
                }
                None if browser::required() => Err(Failed::from(format!(
                    "chromium is required (MODLEARN_REQUIRE_BROWSER=1) but is not at {}",
                    browser::WHERE
                ))),
                None => Ok(Completion::ignored_with(
                    "chromium is not installed: apt-get install -y chromium, or set MODLEARN_CHROMIUM",
                )),
            })
        })
        .collect();
    libtest_mimic::run(&args, trials).exit();
}
