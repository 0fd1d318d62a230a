//! `--web` in a real browser: a basin streamed with `--web` is opened in Debian's Chromium on
//! a virtual display (Xvfb, software rasteriser), and the screenshots must show the map in its
//! classes' colours — the no-roll basin yellow, the roll basin dark blue, in about the basin's
//! proportions — in the browser that watched it fill in, in one that joins after the work is
//! done, and in one shown the recording it wrote by `pitchroll view FILE --web`. `.ci/run` installs `chromium`, `xvfb` and `imagemagick` (whose `import` takes
//! the screenshot); without them this test fails, saying so.

mod common;

use common::{free_port, interrupt, output_of, path_in, temp_dir, wait_at_most, Lines};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long the browsers, the display and the viewer may take to come up and show the map.
const SHOW_DEADLINE: Duration = Duration::from_secs(180);

/// The basin's classes as the viewer draws them (`palette::NO_ROLL`, the first roll colour).
const YELLOW: [u8; 3] = [255, 221, 0];
const DARK_BLUE: [u8; 3] = [25, 55, 140];

/// A child process in a group of its own, stopped with its whole group when dropped (Chromium
/// starts a dozen processes).
struct Group(Option<Child>);

impl Drop for Group {
    /// SIGTERM to the group (Xvfb then removes its socket and lock), SIGKILL after 10 s.
    fn drop(&mut self) {
        if let Some(child) = self.0.take() {
            common::end_group(child, "-TERM", Duration::from_secs(10));
        }
    }
}

/// The pitchroll under test, interrupted (Ctrl-C) and waited for however the test ends; its
/// standard error read as it comes.
struct Interrupted {
    child: Option<Child>,
    stderr: Lines,
}

impl Interrupted {
    fn start(command: &mut Command) -> Self {
        let mut child = command
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = Lines::of(child.stderr.take().unwrap());
        Self {
            child: Some(child),
            stderr,
        }
    }

    /// Ctrl-C, and whether it then ended with success (at most a minute).
    fn stop(&mut self) -> bool {
        let child = self.child.take().expect("not stopped yet");
        interrupt(child.id());
        let ended = wait_at_most(child, Duration::from_secs(60));
        !ended.killed && ended.output.status.success()
    }
}

impl Drop for Interrupted {
    fn drop(&mut self) {
        if let Some(child) = self.child.take() {
            interrupt(child.id());
            wait_at_most(child, Duration::from_secs(60));
        }
    }
}

fn in_group(mut command: Command) -> Group {
    command
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    common::with_default_signals(&mut command);
    Group(Some(command.spawn().unwrap_or_else(|e| {
        panic!(
            "{:?} does not start ({e}): `.ci/run` installs chromium, xvfb and imagemagick",
            command.get_program()
        )
    })))
}

/// A virtual display: its number and the Xvfb serving it.
fn virtual_display() -> (u32, Group) {
    let free = |n: u32| {
        !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
    };
    let display = (100..200)
        .find(|&n| free(n))
        .expect("a free display number");
    let mut xvfb = Command::new("Xvfb");
    xvfb.args([
        &format!(":{display}"),
        "-screen",
        "0",
        "1600x1000x24",
        "-nolisten",
        "tcp",
    ]);
    let server = in_group(xvfb);
    let socket = format!("/tmp/.X11-unix/X{display}");
    let deadline = Instant::now() + Duration::from_secs(30);
    while !Path::new(&socket).exists() {
        assert!(
            Instant::now() < deadline,
            "Xvfb did not start on :{display}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    (display, server)
}

/// Chromium on `display`, opening `url` with a profile of its own.
fn browser(display: u32, url: &str, profile: &Path) -> Group {
    let mut chromium = Command::new("chromium");
    chromium
        .env("DISPLAY", format!(":{display}"))
        .args([
            "--no-sandbox",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-dev-shm-usage",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--window-size=1600,1000",
            "--window-position=0,0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(url);
    in_group(chromium)
}

/// The display's pixels of each colour (within a tolerance per channel), from a screenshot.
fn count_colours(display: u32, shot: &Path) -> (usize, usize) {
    let shot_taken = output_of(
        Command::new("import")
            .env("DISPLAY", format!(":{display}"))
            .args(["-window", "root"])
            .arg(format!("PNG24:{}", shot.display())),
    );
    if !shot_taken.status.success() {
        return (0, 0);
    }
    let mut decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(shot).unwrap()));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let channels = info.color_type.samples();
    if channels < 3 {
        return (0, 0); // grey: no map yet
    }
    let near = |p: &[u8], c: [u8; 3]| (0..3).all(|i| p[i].abs_diff(c[i]) <= 40);
    let (mut yellow, mut blue) = (0, 0);
    for p in pixels[..info.buffer_size()].chunks(channels) {
        if near(p, YELLOW) {
            yellow += 1;
        } else if near(p, DARK_BLUE) {
            blue += 1;
        }
    }
    (yellow, blue)
}

/// Screenshots every two seconds (at most three minutes: the machine may be loaded) until the
/// map shows; the last counts.
fn until_the_map_shows(display: u32, shot: &Path) -> (usize, usize) {
    let deadline = Instant::now() + SHOW_DEADLINE;
    loop {
        let (yellow, blue) = count_colours(display, shot);
        if yellow > 1000 && blue > 50_000 || Instant::now() > deadline {
            return (yellow, blue);
        }
        std::thread::sleep(Duration::from_secs(2));
    }
}

/// The no-roll share of the map's pixels must be the basin's, roughly: 2.8 % of the cells at
/// fig 2c's parameters, drawn a little smaller (their edges blend).
fn assert_the_basin_shows((yellow, blue): (usize, usize), who: &str) {
    assert!(
        yellow > 1000 && blue > 50_000,
        "{who}: the map is not shown ({yellow} yellow, {blue} dark blue pixels)"
    );
    let share = yellow as f64 / (yellow + blue) as f64;
    assert!(
        (0.005..0.06).contains(&share),
        "{who}: yellow is {share:.3} of the map, not the basin's 2.8 %"
    );
}

#[test]
fn a_basin_with_web_shows_in_real_browsers_live_late_and_from_its_file() {
    let dir = temp_dir();
    let (web, stream) = (free_port(), free_port());
    let mut basin = common::pitchroll();
    basin
        .args([
            "basin", "--omega2", "0.46", "--f1", "0.008", "--res", "60x60",
        ])
        .args(["--web", "--web-port", &web.to_string()])
        .args(["--serve-port", &stream.to_string()])
        .arg("--csv")
        .arg(path_in(&dir, "basin.csv"))
        .arg("--png")
        .arg(path_in(&dir, "basin.png"))
        .arg("--rrd")
        .arg(path_in(&dir, "basin.rrd"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut basin = Interrupted::start(&mut basin);
    let line = basin.stderr.until("web viewer on", SHOW_DEADLINE);
    let url = format!("http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{stream}/proxy");
    assert!(line.contains(&url), "{line}");
    let (display, _xvfb) = virtual_display();
    let shot = path_in(&dir, "shot.png");
    {
        // A browser watching from the start: once the basin is done, its map is there.
        let _watching = browser(display, &url, &path_in(&dir, "profile-1"));
        basin
            .stderr
            .until("still serving", common::COMMAND_DEADLINE);
        assert_the_basin_shows(until_the_map_shows(display, &shot), "the browser watching");
    }
    // A browser joining once the work is done gets the whole stream from the server.
    let _late = browser(display, &url, &path_in(&dir, "profile-2"));
    assert_the_basin_shows(until_the_map_shows(display, &shot), "the late browser");
    assert!(basin.stop(), "{}", basin.stderr.seen());
    drop(_late);
    // The recording it wrote, served by `view --web` to a third browser.
    let (web, stream) = (free_port(), free_port());
    let mut view = common::pitchroll();
    view.args(["view"])
        .arg(path_in(&dir, "basin.rrd"))
        .args(["--web", "--web-port", &web.to_string()])
        .args(["--serve-port", &stream.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut view = Interrupted::start(&mut view);
    let line = view.stderr.until("web viewer on", SHOW_DEADLINE);
    let url = format!("http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{stream}/proxy");
    assert!(line.contains(&url), "{line}");
    view.stderr.until("press Ctrl-C to stop", SHOW_DEADLINE);
    let _viewing = browser(display, &url, &path_in(&dir, "profile-3"));
    assert_the_basin_shows(
        until_the_map_shows(display, &shot),
        "the recording's viewer",
    );
    assert!(view.stop(), "{}", view.stderr.seen());
}

#[test]
fn view_refuses_what_it_cannot_show_by_name() {
    let dir = temp_dir();
    let not_rrd = path_in(&dir, "not.rrd");
    std::fs::write(&not_rrd, "hello").unwrap();
    let missing = path_in(&dir, "missing.rrd");
    for (file, needle) in [
        (&missing, "missing.rrd"),
        (&not_rrd, "not a Rerun recording"),
    ] {
        let output = common::run(&["view", file.to_str().unwrap(), "--web", "--web-port", "0"]);
        common::refused(&output, needle);
    }
    // Without --web and without a native viewer: how to get one, or to use --web.
    let output = output_of(
        common::pitchroll()
            .args(["view", not_rrd.to_str().unwrap()])
            .env("PATH", "/nonexistent")
            .env_remove("RERUN_CLI"),
    );
    let stderr = common::refused(&output, "pip install rerun-sdk==0.36.3");
    assert!(stderr.contains("--web"), "{stderr}");
}
