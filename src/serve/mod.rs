//! `nlcsg serve`: a page on 127.0.0.1 that shows a model's picture and keeps it live as its
//! parameters, the camera or (for a model file) its text change.
//!
//! - `GET /render.png?…` the picture (`picture.rs`; [`request`] reads the fields), the same bytes as
//!   `nlcsg render` with the same settings; its `x-nlcsg-stats` header carries `--stats`'s
//!   figures and `x-nlcsg-command` the `nlcsg render` command that makes the same picture.
//! - `GET /model` the model's name, parameters (with slider ranges) and whether it is a file.
//! - `GET /source`, `POST /source` (`edit.rs`) a model file's text, and a new text checked by the
//!   language crate and, when it has no mistakes, interpreted from then on (nothing is
//!   compiled); its mistakes come back at their line and column. `POST /save` writes a text
//!   to that one file, and nowhere else: nothing in a request names a path.
//! - `GET /progress` server-sent events: tiles done of the newest render.
//! - `GET /stats` renders started, superseded, edits and saves.
//!
//! Requests whose `Host` or `Origin` is not the server's own are refused (DNS rebinding); image
//! size, samples, text size and renders in flight are bounded, each refusal a 4xx with a
//! message. Renders run on rayon's threads (through `spawn_blocking`), never on the server's.

mod edit;
mod json;
mod models;
mod picture;
pub mod request;

use crate::flags::RenderFlags;
use crate::target::{target, Live, Target};
use crate::usage::{CliError as Error, CliResult as Result};
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use nlcsg_runtime::error::Error as RtError;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::render::Progress;
use request::Refusal;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};

pub use request::{MAX_SIDE, MAX_SPP};
/// Renders at once; more are refused (429) rather than queued.
pub const MAX_IN_FLIGHT: usize = 2;
/// Model texts checked and built at once (`POST /source`); more are refused (429).
pub const MAX_CHECKS: usize = 2;
/// How long `POST /source` waits for a text to be checked and built before it answers that
/// the model is too much for the preview.
pub const CHECK_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(30);
/// The longest model text a request may send.
pub const MAX_SOURCE_BYTES: usize = 256 * 1024;

/// The model as it stands: built in, or a model file's last text without mistakes (its text
/// in `target.file`).
struct Current {
    target: Target,
    /// Its last built models.
    models: models::Models,
}

struct Server {
    /// The model as the command line named it (a built-in's name or a file's path).
    model_arg: String,
    system: Option<String>,
    /// The one file requests may write: the model file, if it is one.
    file: Option<PathBuf>,
    current: RwLock<Arc<Current>>,
    base: RenderFlags,
    /// The `Host` values this server answers to.
    hosts: Vec<String>,
    in_flight: Arc<tokio::sync::Semaphore>,
    /// Texts being checked and built (`POST /source`).
    checks: Arc<tokio::sync::Semaphore>,
    /// The newest render that asked to supersede older ones (`supersede=1`, what the page
    /// sends): a newer one stops it.
    newest: Mutex<Option<Live>>,
    renders: AtomicU64,
    /// Models built for pictures (a picture of a model kept builds none).
    builds: AtomicU64,
    cancelled: AtomicU64,
    edits: AtomicU64,
    saves: AtomicU64,
}

impl Server {
    fn current(&self) -> Arc<Current> {
        self.current
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

/// Refuses a request that names its host twice or two ways (two `Host` headers, or an
/// absolute-form request line whose host is not its `Host`) with 400, and one whose `Host` is
/// not this server's, or whose `Origin` (sent by browsers on cross-site requests) is another
/// site's, with 403 (DNS rebinding).
fn check_origin(
    s: &Server,
    uri: &axum::http::Uri,
    headers: &HeaderMap,
) -> std::result::Result<(), Refusal> {
    let mut hosts = headers.get_all(header::HOST).iter();
    let host = hosts.next().and_then(|h| h.to_str().ok()).unwrap_or("");
    if hosts.next().is_some() {
        return Err((
            StatusCode::BAD_REQUEST,
            "the request has more than one `Host` header".into(),
        ));
    }
    if let Some(named) = uri.authority() {
        if named.as_str() != host {
            return Err((
                StatusCode::BAD_REQUEST,
                format!(
                    "the request line names host `{named}`, its `Host` header `{host}`: they \
                     must be one"
                ),
            ));
        }
    }
    if !s.hosts.iter().any(|h| h == host) {
        return Err((
            StatusCode::FORBIDDEN,
            format!("Host `{host}` is not this server (DNS rebinding is refused)"),
        ));
    }
    if let Some(origin) = headers.get(header::ORIGIN) {
        let origin = origin.to_str().unwrap_or("");
        if !s.hosts.iter().any(|h| origin == format!("http://{h}")) {
            return Err((
                StatusCode::FORBIDDEN,
                format!(
                    "requests from `{origin}` are refused: only this server's own page may ask"
                ),
            ));
        }
    }
    Ok(())
}

/// Every request passes [`check_origin`] before its handler runs.
async fn guard(
    State(s): State<Arc<Server>>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    match check_origin(&s, request.uri(), request.headers()) {
        Ok(()) => next.run(request).await,
        Err(r) => refused(r),
    }
}

fn refused((code, message): Refusal) -> Response {
    (
        code,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        message,
    )
        .into_response()
}

fn json(code: StatusCode, body: String) -> Response {
    (code, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// A slider for parameter `p`: its range where the model gives one (`in lo..hi`), by 1 where
/// the range and the default are whole and the range wider than 1, else in a hundred steps. Without a range, from the
/// default `v`: 0 (or −2|v|) to 2|v|, by 1 for a whole non-zero default (a depth, a count),
/// else in a hundred steps; 0 to 1 for 0.
fn slider(p: &nlcsg_runtime::graph::Param) -> (f64, f64, f64) {
    let v = p.default;
    if let Some([lo, hi]) = p.range {
        // 0..1 is a share (a taper), 0..16 a count.
        let whole = [lo, hi, v].iter().all(|x| x.fract() == 0.0) && hi - lo > 1.0;
        let step = if whole || hi == lo {
            1.0
        } else {
            (hi - lo) / 100.0
        };
        return (lo, hi, step);
    }
    if v == 0.0 {
        return (0.0, 1.0, 0.01);
    }
    let max = 2.0 * v.abs();
    let min = if v < 0.0 { -max } else { 0.0 };
    let step = if v.fract() == 0.0 { 1.0 } else { max / 100.0 };
    (min, max, step)
}

/// The model's name and parameters as JSON: `{"name", "file", "params": [{"name", "value",
/// "min", "max", "step"}, …], "lod"}` (values are the server's `-D` over the defaults; `lod`:
/// whether level of detail can end any of its recursions).
fn model_json(s: &Server, g: &Graph, name: &str) -> String {
    let values = g
        .values_with(&s.base.defines)
        .unwrap_or_else(|_| g.defaults());
    let params: Vec<String> = g
        .params
        .iter()
        .zip(&values)
        .filter(|(p, _)| !p.local)
        .map(|(p, &v)| {
            let (min, max, step) = slider(p);
            json::object(&[
                ("name", json::string(&p.name)),
                ("value", json::number(v)),
                ("min", json::number(min.min(v))),
                ("max", json::number(max.max(v))),
                ("step", json::number(step)),
            ])
        })
        .collect();
    json::object(&[
        ("name", json::string(name)),
        (
            "file",
            s.file
                .as_ref()
                .map_or("null".into(), |p| json::string(&p.display().to_string())),
        ),
        ("params", json::array(&params)),
        (
            "lod",
            (if g.has_level_of_detail() {
                "true"
            } else {
                "false"
            })
            .into(),
        ),
    ])
}

async fn model_info(State(s): State<Arc<Server>>) -> Response {
    let c = s.current();
    json(
        StatusCode::OK,
        model_json(&s, &c.target.graph, &c.target.name),
    )
}

/// Server-sent events, one each time the newest render's progress changes:
/// `{"done": tiles, "total": tiles}`.
async fn progress(State(s): State<Arc<Server>>) -> Response {
    let stream = futures_util::stream::unfold((s, (u64::MAX, 0)), |(s, last)| async move {
        loop {
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
            let now = s
                .newest
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .as_ref()
                .map_or((0, 0), |l: &Live| Progress::tiles(&l.progress));
            if now != last {
                let data =
                    json::object(&[("done", now.0.to_string()), ("total", now.1.to_string())]);
                return Some((
                    Ok::<_, std::convert::Infallible>(Event::default().data(data)),
                    (s, now),
                ));
            }
        }
    });
    Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response()
}

/// What the server has done: `{"renders", "running", "builds", "cancelled", "edits", "saves"}`
/// (renders started, those running now, models built for them, those stopped because a newer
/// request superseded them or their client went away, texts taken, files written).
async fn stats(State(s): State<Arc<Server>>) -> Response {
    let n = |a: &AtomicU64| a.load(Ordering::Relaxed).to_string();
    json(
        StatusCode::OK,
        json::object(&[
            ("renders", n(&s.renders)),
            (
                "running",
                (MAX_IN_FLIGHT - s.in_flight.available_permits()).to_string(),
            ),
            ("builds", n(&s.builds)),
            ("cancelled", n(&s.cancelled)),
            ("edits", n(&s.edits)),
            ("saves", n(&s.saves)),
        ]),
    )
}

async fn page() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'self'; img-src 'self' blob:; script-src 'unsafe-inline' 'self'; style-src 'unsafe-inline'",
            ),
        ],
        PAGE,
    )
        .into_response()
}

/// The page: the picture, a control per parameter, the camera on the mouse, the model file's
/// text, the figures of the last render.
const PAGE: &str = include_str!("page.html");

/// The `Host` values a server bound to `addr` answers to.
fn hosts_for(addr: SocketAddr) -> Vec<String> {
    let port = addr.port();
    let mut hosts = vec![format!("{}:{port}", addr.ip())];
    if addr.ip().is_loopback() {
        hosts.push(format!("localhost:{port}"));
        hosts.push(format!("127.0.0.1:{port}"));
    }
    hosts
}

/// A server for `model` bound to `addr` (port 0: any free port), running on a thread of its
/// own; returns the address it listens on.
pub fn spawn(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    addr: SocketAddr,
) -> Result<SocketAddr> {
    let (listener, app, bound) = prepare(model, system, flags, addr)?;
    std::thread::spawn(move || {
        if let Ok(rt) = runtime() {
            let _ = rt.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(listener)?;
                axum::serve(listener, app).await
            });
        }
    });
    Ok(bound)
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| RtError::Internal(format!("cannot start the server's runtime: {e}")).into())
}

fn prepare(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    addr: SocketAddr,
) -> Result<(std::net::TcpListener, Router, SocketAddr)> {
    let t = target(model, system)?;
    // The model and the flags are checked once, before anything listens.
    t.graph.values_with(&flags.defines)?;
    let file = t.file.is_some().then(|| PathBuf::from(model));
    let listener = std::net::TcpListener::bind(addr)
        .map_err(|e| Error::Usage(format!("cannot listen on {addr}: {e}")))?;
    listener
        .set_nonblocking(true)
        .map_err(|e| RtError::Internal(e.to_string()))?;
    let bound = listener
        .local_addr()
        .map_err(|e| RtError::Internal(e.to_string()))?;
    let server = Arc::new(Server {
        model_arg: model.to_string(),
        system: system.map(str::to_string),
        file,
        current: RwLock::new(Arc::new(Current {
            target: t,
            models: models::Models::default(),
        })),
        base: flags.clone(),
        hosts: hosts_for(bound),
        in_flight: Arc::new(tokio::sync::Semaphore::new(MAX_IN_FLIGHT)),
        checks: Arc::new(tokio::sync::Semaphore::new(MAX_CHECKS)),
        newest: Mutex::new(None),
        renders: AtomicU64::new(0),
        builds: AtomicU64::new(0),
        cancelled: AtomicU64::new(0),
        edits: AtomicU64::new(0),
        saves: AtomicU64::new(0),
    });
    let app = Router::new()
        .route("/", get(page))
        .route("/model", get(model_info))
        .route("/render.png", get(picture::render_png))
        .route("/source", get(edit::get_source).post(edit::edit))
        .route("/save", axum::routing::post(edit::save))
        .route("/progress", get(progress))
        .route("/stats", get(stats))
        .layer(axum::middleware::from_fn_with_state(server.clone(), guard))
        .layer(DefaultBodyLimit::max(MAX_SOURCE_BYTES))
        .with_state(server);
    Ok((listener, app, bound))
}

/// `nlcsg serve`: listens on `ip:port` (loopback unless asked otherwise, with a warning) until
/// the process ends.
pub fn run(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    ip: IpAddr,
    port: u16,
) -> Result<()> {
    if !ip.is_loopback() {
        eprintln!(
            "warning: serving on {ip}, not only this machine: anyone who can reach it can render (and read the model)"
        );
    }
    let (listener, app, bound) = prepare(model, system, flags, SocketAddr::new(ip, port))?;
    println!("serving {model} at http://{bound}/ (Ctrl-C to stop)");
    runtime()?.block_on(async move {
        let listener = tokio::net::TcpListener::from_std(listener)
            .map_err(|e| RtError::Internal(e.to_string()))?;
        axum::serve(listener, app)
            .await
            .map_err(|e| RtError::Internal(format!("the server stopped: {e}")).into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliders_span_the_range_or_twice_the_default() {
        let p = |default: f64, range: Option<[f64; 2]>| nlcsg_runtime::graph::Param {
            name: "p".into(),
            default,
            local: false,
            range,
        };
        assert_eq!(slider(&p(6.0, None)), (0.0, 12.0, 1.0));
        assert_eq!(slider(&p(0.0, None)), (0.0, 1.0, 0.01));
        assert_eq!(slider(&p(-0.5, None)), (-1.0, 1.0, 0.01));
        assert_eq!(slider(&p(0.25, None)), (0.0, 0.5, 0.005));
        assert_eq!(slider(&p(6.0, Some([0.0, 16.0]))), (0.0, 16.0, 1.0));
        assert_eq!(slider(&p(0.0, Some([0.0, 1.0]))), (0.0, 1.0, 0.01));
    }
}
