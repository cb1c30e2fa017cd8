//! `nlcsg serve`'s page in headless Chromium, driven through ChromeDriver (W3C WebDriver over
//! HTTP): open it on a model file, move a slider and orbit the camera and see the picture
//! change, type a mistake and see it at its line, fix it and see the picture again, save.
//! Screenshots are kept in `target/browser-test/`.
//!
//! Needs Debian's `chromium` and `chromium-driver` (`.ci/run` installs them). Without them the
//! test says so and passes, unless `NLCSG_BROWSER_TEST=1` (CI sets it), when it fails.

use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// One HTTP/1.1 request with a JSON body; the response's JSON.
fn http(addr: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> Value {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).unwrap();
    // ChromeDriver keeps the connection open whatever the request says: read to the end of
    // the body its Content-Length gives.
    let mut raw = vec![];
    let mut buf = [0u8; 65536];
    let (split, length) = loop {
        let n = s.read(&mut buf).unwrap();
        assert!(
            n > 0,
            "{method} {path}: the connection closed before the headers"
        );
        raw.extend_from_slice(&buf[..n]);
        if let Some(split) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .map(|v| v.trim().parse::<usize>().unwrap());
            break (split, length);
        }
    };
    let length = length.expect("a Content-Length");
    while raw.len() < split + 4 + length {
        let n = s.read(&mut buf).unwrap();
        assert!(
            n > 0,
            "{method} {path}: the connection closed inside the body"
        );
        raw.extend_from_slice(&buf[..n]);
    }
    let payload = &raw[split + 4..split + 4 + length];
    serde_json::from_slice(payload).unwrap_or_else(|e| {
        panic!(
            "{method} {path}: not JSON ({e}): {}",
            String::from_utf8_lossy(payload)
        )
    })
}

fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let digits: Vec<u8> = text
        .bytes()
        .filter(|c| c.is_ascii_alphanumeric() || *c == b'+' || *c == b'/')
        .map(value)
        .collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut n = 0u32;
        for (i, d) in chunk.iter().enumerate() {
            n |= (*d as u32) << (18 - 6 * i);
        }
        out.extend_from_slice(&n.to_be_bytes()[1..chunk.len()]);
    }
    out
}

/// ChromeDriver, stopped when dropped.
struct Driver {
    child: Child,
    addr: SocketAddr,
    session: String,
    /// Chromium's profile folder, removed with the driver.
    profile: PathBuf,
}

impl Drop for Driver {
    fn drop(&mut self) {
        // Ends the session (and its Chromium); the answer is read once, not to a close that
        // ChromeDriver never makes.
        let _ = TcpStream::connect(self.addr).map(|mut s| {
            let _ = s.set_read_timeout(Some(Duration::from_secs(10)));
            let _ = write!(
                s,
                "DELETE /session/{} HTTP/1.1\r\nHost: {}\r\nContent-Length: 0\r\n\r\n",
                self.session, self.addr
            );
            let _ = s.read(&mut [0u8; 4096]);
        });
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// A folder removed when dropped, whether the test passes or panics.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl Driver {
    fn start() -> Driver {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let child = Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let start = Instant::now();
        while TcpStream::connect(addr).is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "chromedriver does not listen"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let profile = std::env::temp_dir().join(format!("nlcsg-chromium-{}", std::process::id()));
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": CHROMIUM,
                "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                         "--no-first-run", "--disable-background-networking",
                         "--disable-component-update", "--disable-sync",
                         "--disable-dev-shm-usage", "--window-size=1500,860",
                         "--force-device-scale-factor=1",
                         format!("--user-data-dir={}", profile.display())]
            }
        }}});
        let mut d = Driver {
            child,
            addr,
            session: String::new(),
            profile,
        };
        let r = http(addr, "POST", "/session", Some(&caps));
        d.session = r["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {r}"))
            .to_string();
        d
    }

    fn call(&self, method: &str, what: &str, body: Value) -> Value {
        let path = format!("/session/{}/{what}", self.session);
        let body = (method == "POST").then_some(&body);
        let r = http(self.addr, method, &path, body);
        if r["value"].get("error").is_some() {
            panic!("{what}: {}", r["value"]);
        }
        r["value"].clone()
    }

    fn run(&self, script: &str) -> Value {
        self.call(
            "POST",
            "execute/sync",
            json!({"script": script, "args": []}),
        )
    }

    fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            "element",
            json!({"using": "css selector", "value": css}),
        );
        v.as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .unwrap()
            .to_string()
    }

    /// Waits until `script` returns something other than null or false, and returns it.
    fn wait_for(&self, what: &str, script: &str) -> Value {
        let start = Instant::now();
        loop {
            let v = self.run(script);
            if !(v.is_null() || v == Value::Bool(false)) {
                return v;
            }
            if start.elapsed() > Duration::from_secs(90) {
                let status = self.run("return document.getElementById('status').textContent");
                panic!("waited 90 s for {what}; the page says: {status}");
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn screenshot(&self, dir: &Path, name: &str) {
        let v = self.call("GET", "screenshot", Value::Null);
        let png = base64(v.as_str().unwrap());
        assert!(png.starts_with(b"\x89PNG"), "a screenshot is a PNG");
        std::fs::write(dir.join(name), png).unwrap();
    }
}

/// The newest full picture's number and a hash of its bytes, once the page shows one newer
/// than `after`.
const FINAL_PICTURE: &str = r#"
    const img = document.getElementById('picture');
    if (img.dataset.final !== '1' || +img.dataset.ticket <= AFTER || !img.complete || !img.naturalWidth) return null;
    const c = document.createElement('canvas');
    c.width = img.naturalWidth; c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const px = g.getImageData(0, 0, c.width, c.height).data;
    let h = 2166136261;
    for (let i = 0; i < px.length; i++) h = Math.imul(h ^ px[i], 16777619) >>> 0;
    return [+img.dataset.ticket, h, img.naturalWidth];
"#;

/// Where the picture is drawn and what is on top there: its drawn rectangle (inside the
/// `img` element, as its `object-fit` places it), whether that lies inside the viewport, its
/// aspect against the picture's own, and whether the element at its centre is the picture.
const PICTURE_SEEN: &str = r#"
    const img = document.getElementById('picture');
    const r = img.getBoundingClientRect();
    const nw = img.naturalWidth, nh = img.naturalHeight;
    let w = r.width, h = r.height;
    if (getComputedStyle(img).objectFit === 'contain') {
        const s = Math.min(r.width / nw, r.height / nh);
        w = nw * s; h = nh * s;
    }
    const x = r.left + (r.width - w) / 2, y = r.top + (r.height - h) / 2;
    const top = document.elementFromPoint(x + w / 2, y + h / 2);
    return {
        inside: x >= 0 && y >= 0 && x + w <= innerWidth + 0.5 && y + h <= innerHeight + 0.5,
        stretch: (w / h) / (nw / nh),
        width: w, height: h, viewport: [innerWidth, innerHeight],
        on_top: top === img,
    };
"#;

/// A person sees the picture: inside the viewport, as wide and as tall as it is drawn, not
/// stretched, and not covered. (The page once laid a picture out 554 × 2152 below the visible
/// area beside a long model file, and a test that read its pixels passed.)
fn assert_picture_seen(d: &Driver, when: &str) {
    let v = d.run(PICTURE_SEEN);
    assert_eq!(
        v["inside"],
        json!(true),
        "{when}: the picture is not in view: {v}"
    );
    assert_eq!(
        v["on_top"],
        json!(true),
        "{when}: the picture is covered: {v}"
    );
    let stretch = v["stretch"].as_f64().unwrap();
    assert!(
        (stretch - 1.0).abs() < 0.01,
        "{when}: the picture is stretched: {v}"
    );
    assert!(
        v["width"].as_f64().unwrap() >= 300.0,
        "{when}: the picture is tiny: {v}"
    );
}

fn picture_after(d: &Driver, what: &str, after: u64) -> (u64, u64) {
    eprintln!("waiting for {what}");
    let v = d.wait_for(what, &FINAL_PICTURE.replace("AFTER", &after.to_string()));
    assert_eq!(v[2], 320, "the full picture is the size the address asks");
    (v[0].as_u64().unwrap(), v[1].as_u64().unwrap())
}

fn artifacts() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser-test");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_page_follows_sliders_the_camera_and_the_models_text() {
    if !(Path::new(CHROMIUM).exists() && Path::new(CHROMEDRIVER).exists()) {
        assert!(
            std::env::var("NLCSG_BROWSER_TEST").as_deref() != Ok("1"),
            "NLCSG_BROWSER_TEST=1 but {CHROMIUM} or {CHROMEDRIVER} is missing (apt-get install chromium chromium-driver)"
        );
        eprintln!(
            "skipped: no {CHROMIUM} and {CHROMEDRIVER} (apt-get install chromium chromium-driver)"
        );
        return;
    }
    let dir = TempDir(std::env::temp_dir().join(format!("nlcsg-browser-{}", std::process::id())));
    std::fs::create_dir_all(&dir.0).unwrap();
    let file = dir.0.join("sierpinski.nlcsg");
    // Longer than the window is tall (120 lines of notes below the model): the picture must
    // stay in view, the text scroll inside its own box.
    let mut original = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/files/sierpinski.nlcsg"),
    )
    .unwrap();
    for i in 0..120 {
        original += &format!("// a note, line {i} of the notes below the model\n");
    }
    std::fs::write(&file, &original).unwrap();
    let addr = nlcsg::serve::spawn(
        file.to_str().unwrap(),
        None,
        &nlcsg::flags::RenderFlags::default(),
        "127.0.0.1:0".parse().unwrap(),
    )
    .unwrap();
    let shots = artifacts();
    let d = Driver::start();
    d.call(
        "POST",
        "url",
        json!({"url": format!("http://{addr}/?size=320x240&spp=1")}),
    );

    // Opened: a full picture, the model's text, a slider per parameter.
    let (t0, h0) = picture_after(&d, "the first picture", 0);
    let sliders = d
        .run("return [...document.querySelectorAll('#params input[type=range]')].map(s => s.name)");
    assert_eq!(sliders, json!(["depth", "taper", "taper_all"]));
    assert_eq!(
        d.run("return document.getElementById('lod-box').hidden"),
        json!(false),
        "the Sierpinski's recursion can end early: level of detail is offered"
    );
    assert_eq!(
        d.run("return document.getElementById('text').value"),
        json!(original)
    );
    d.screenshot(&shots, "1-opened.png");
    assert_picture_seen(&d, "opened");

    // A slider moved with the keyboard, as a person would: depth 6 → 5.
    let depth = d.element("#params input[name=depth][type=range]");
    d.call(
        "POST",
        &format!("element/{depth}/value"),
        json!({"text": "\u{E012}"}),
    );
    let (t1, h1) = picture_after(&d, "the picture after the slider", t0);
    assert_ne!(h1, h0, "moving the depth slider changes the picture");
    assert_eq!(
        d.run("return document.querySelector('#params input[name=depth][type=number]').value"),
        json!("5")
    );
    d.screenshot(&shots, "2-slider.png");

    // The camera orbited by dragging across the picture.
    let view = d.element("#view");
    d.call(
        "POST",
        "actions",
        json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
            "actions": [
                {"type": "pointerMove", "origin": {"element-6066-11e4-a52e-4f735466cecf": view}, "x": 0, "y": 0},
                {"type": "pointerDown", "button": 0},
                {"type": "pointerMove", "duration": 200, "origin": "pointer", "x": -120, "y": 30},
                {"type": "pointerUp", "button": 0}]}]}),
    );
    let (t2, h2) = picture_after(&d, "the picture after orbiting", t1);
    assert_ne!(h2, h1, "orbiting changes the picture");
    let command = d.run("return document.getElementById('command').textContent");
    assert!(
        command.as_str().unwrap().contains("--camera"),
        "the command line follows the camera: {command}"
    );
    d.screenshot(&shots, "3-orbit.png");

    // A mistake typed into the model: seen at its line, the picture kept.
    let line = original
        .lines()
        .position(|l| l.contains("sphere(1.0)"))
        .unwrap()
        + 1;
    let broken = original.replace("sphere(1.0)", "spheer(1.0)");
    let set_text = |t: &str| {
        d.run(&format!(
            "const e = document.getElementById('text'); e.value = {}; e.dispatchEvent(new Event('input'));",
            serde_json::to_string(t).unwrap()
        ))
    };
    set_text(&broken);
    let errors = d.wait_for(
        "the mistake to be shown",
        "const e = [...document.querySelectorAll('#errors div')].map(d => d.textContent); return e.length ? e : null",
    );
    let first = errors[0].as_str().unwrap();
    assert!(
        first.starts_with(&format!("{line}:")) && first.contains("spheer"),
        "the mistake at line {line}: {errors}"
    );
    assert_eq!(
        d.run("return [...document.querySelectorAll('#gutter .err')].map(s => +s.textContent)"),
        json!([line])
    );
    assert_eq!(
        d.run("return document.getElementById('stale').style.display"),
        json!("block")
    );
    d.screenshot(&shots, "4-mistake.png");

    // Fixed, and changed: the picture follows the new text; the file is untouched until Save.
    let fixed = original.replace("0.85, 0.55, 0.18", "0.2, 0.5, 0.9");
    set_text(&fixed);
    let (_, h3) = picture_after(&d, "the picture of the fixed text", t2);
    assert_ne!(h3, h2, "the new colour changes the picture");
    assert_eq!(
        d.run("return document.querySelectorAll('#errors div').length"),
        json!(0)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), original);
    d.screenshot(&shots, "5-fixed.png");
    assert_picture_seen(&d, "after the fixed text");
    d.call(
        "POST",
        &format!("element/{}/click", d.element("#save")),
        json!({}),
    );
    d.wait_for(
        "the text to be saved",
        "return document.getElementById('saved').textContent.startsWith('saved')",
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), fixed);
}
