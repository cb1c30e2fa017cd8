//! `GET /render.png`: a picture as a PNG, the same bytes as `nlcsg render` with the same
//! settings, with its `--stats` figures and the command line that makes it.

use super::request::PictureRequest;
use super::{json, refused, Server, MAX_IN_FLIGHT};
use crate::target::{film_for, render_built, Live, Rendered};
use crate::usage::CliError as Error;
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use nlcsg_runtime::error::Error as RtError;
use std::sync::atomic::Ordering;
use std::sync::Arc;

pub(super) async fn render_png(
    State(s): State<Arc<Server>>,
    RawQuery(query): RawQuery,
) -> Response {
    let req = match PictureRequest::parse(&s.base, query.as_deref().unwrap_or("")) {
        Ok(r) => r,
        Err(r) => return refused(r),
    };
    let live = Live {
        orbit: req.orbit,
        ..Live::default()
    };
    // The render this one supersedes is stopped first, even when this one must wait (429):
    // so the page's retry finds a free slot as soon as that render reaches its next tile.
    if req.supersede {
        let mut newest = s.newest.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(old) = newest.replace(live.clone()) {
            old.cancel.cancel();
        }
    }
    let Ok(permit) = s.in_flight.clone().try_acquire_owned() else {
        return refused((
            StatusCode::TOO_MANY_REQUESTS,
            format!("{MAX_IN_FLIGHT} renders are already running; try again"),
        ));
    };
    s.renders.fetch_add(1, Ordering::Relaxed);
    let current = s.current();
    let flags = req.flags.clone();
    // A client that goes away before its picture is done drops this handler: then its render
    // is stopped (at its next tile), and its slot is held until it has stopped.
    let stop_if_gone = StopIfGone(Some(live.cancel.clone()));
    let server = s.clone();
    let done = tokio::task::spawn_blocking(move || {
        let _slot = permit;
        let built = current
            .models
            .get(&current.target, &flags)
            .map(|(m, i, built)| {
                if built {
                    server.builds.fetch_add(1, Ordering::Relaxed);
                }
                (m, i)
            });
        let r = built
            .and_then(|b| render_built(&current.target, &flags, &live, b))
            .and_then(|mut r| {
                film_for(&mut r.out.film, &flags, true);
                let png = r.out.film.png_bytes()?;
                Ok((png, r, current))
            });
        if matches!(r, Err(Error::Library(RtError::Cancelled))) {
            server.cancelled.fetch_add(1, Ordering::Relaxed);
        }
        r
    })
    .await;
    stop_if_gone.disarm();
    match done {
        Ok(Ok((png, rendered, current))) => {
            let mut response = ([(header::CONTENT_TYPE, "image/png")], png).into_response();
            let h = response.headers_mut();
            let stats = stats_json(&rendered);
            let command = command_line(&s, &req, &rendered);
            for (name, value) in [("x-nlcsg-stats", stats), ("x-nlcsg-command", command)] {
                if let Ok(v) = HeaderValue::from_str(&value) {
                    h.insert(name, v);
                }
            }
            h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
            if req.download {
                let w = rendered.out.film.width;
                let ht = rendered.out.film.height;
                let file = format!("{}-{w}x{ht}.png", current.target.name).replace(
                    |c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '.',
                    "_",
                );
                if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{file}\"")) {
                    h.insert(header::CONTENT_DISPOSITION, v);
                }
            }
            response
        }
        Ok(Err(Error::Library(RtError::Cancelled))) => refused((
            StatusCode::CONFLICT,
            "superseded by a newer request: this render was stopped".into(),
        )),
        Ok(Err(e)) => refused((StatusCode::BAD_REQUEST, e.to_string())),
        Err(e) => refused((
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("the render failed: {e}"),
        )),
    }
}

/// Stops a render when dropped armed: its request's handler was dropped, as hyper does when
/// the client closes the connection before the answer.
struct StopIfGone(Option<nlcsg_runtime::render::Cancel>);

impl StopIfGone {
    /// The answer is ready: nothing to stop.
    fn disarm(mut self) {
        self.0 = None;
    }
}

impl Drop for StopIfGone {
    fn drop(&mut self) {
        if let Some(c) = self.0.take() {
            c.cancel();
        }
    }
}

/// `--stats`'s figures of one render, as JSON.
fn stats_json(r: &Rendered) -> String {
    let s = &r.out.stats;
    let t = &s.traversal;
    let rays = t.rays.max(1) as f64;
    let lines = s.refine.polylines;
    json::object(&[
        ("seconds", json::number(s.elapsed.as_secs_f64())),
        ("rays", t.rays.to_string()),
        ("box_tests_per_ray", json::number(t.box_tests as f64 / rays)),
        (
            "node_visits_per_ray",
            json::number(t.node_visits as f64 / rays),
        ),
        ("model_bytes", s.memory.total_bytes().to_string()),
        ("cache_entries", s.memory.cache_entries.to_string()),
        ("past_cap_states", s.memory.past_cap_states.to_string()),
        ("curved_rays", lines.to_string()),
        (
            "points_per_curved_ray",
            json::number(s.refine.points as f64 / lines.max(1) as f64),
        ),
        ("capped", s.refine.capped.to_string()),
        (
            "hints",
            json::array(
                &crate::target::hints(&*r.model, s, true)
                    .iter()
                    .map(|h| json::string(h))
                    .collect::<Vec<_>>(),
            ),
        ),
        ("lod_cuts", t.lod_cuts.to_string()),
        (
            "mode",
            json::string(if r.interpreted {
                "interpreted"
            } else {
                "compiled"
            }),
        ),
    ])
}

/// The `nlcsg render` command that makes the picture of `req`, byte for byte.
fn command_line(s: &Server, req: &PictureRequest, r: &Rendered) -> String {
    let f = &req.flags;
    let quote = |a: &str| {
        if a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./,=+".contains(c))
        {
            a.to_string()
        } else {
            format!("'{}'", a.replace('\'', r"'\''"))
        }
    };
    let film = &r.out.film;
    let mut c = format!("nlcsg render {}", quote(&s.model_arg));
    if let Some(sys) = &s.system {
        c += &format!(" --system {}", quote(sys));
    }
    c += &format!(" --width {} --height {}", film.width, film.height);
    if let Some(spp) = f.spp {
        c += &format!(" --spp {spp}");
    }
    for (k, v) in &f.defines {
        c += &format!(" -D {}={v}", quote(k));
    }
    if req.orbit != Default::default() {
        let cam = &r.camera;
        let v = |p: nlcsg_runtime::glam::DVec3| format!("{},{},{}", p.x, p.y, p.z);
        c += &format!(
            " --camera {} --look-at {}",
            quote(&v(cam.position)),
            quote(&v(cam.look_at))
        );
    }
    if let Some(fov) = f.fov {
        c += &format!(" --fov {fov}");
    }
    if let Some(px) = f.lod.filter(|&px| px > 0.0) {
        c += &format!(" --lod {px}");
    }
    if let Some(e) = f.epsilon {
        c += &format!(" --epsilon {}", crate::flags::epsilon_text(e));
    }
    if let Some(refine) = f.refine {
        c += match refine {
            crate::flags::RefineArg::Lazy => " --refine lazy",
            crate::flags::RefineArg::UpFront => " --refine up-front",
        };
    }
    if let Some(aov) = f.aov {
        c += &format!(" --aov {}", aov.name());
    }
    for (flag, value) in [
        ("--seed", f.seed.map(|x| x.to_string())),
        ("--bounces", f.bounces.map(|x| x.to_string())),
        ("--bounds-cap", f.bounds_cap.map(|x| x.to_string())),
        ("--max-depth", f.max_depth.map(|x| x.to_string())),
    ] {
        if let Some(v) = value {
            c += &format!(" {flag} {v}");
        }
    }
    if f.interpret {
        c += " --interpret";
    }
    c
}
