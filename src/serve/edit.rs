//! A model file's text: read (`GET /source`), replaced by a new text that the language crate
//! checks and the interpreter then runs (`POST /source`, mistakes at their line and column),
//! and written back to that one file on an explicit save (`POST /save`).

use super::models::Models;
use super::{json, model_json, refused, Current, Server, CHECK_TIME_LIMIT, MAX_CHECKS};
use crate::model_file;
use crate::target::Target;
use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use nlcsg_lang::front;
use std::sync::atomic::Ordering;
use std::sync::Arc;

fn no_file() -> Response {
    refused((
        StatusCode::NOT_FOUND,
        "this server shows a built-in model: there is no model file to edit (serve a .nlcsg file for that)".into(),
    ))
}

pub(super) async fn get_source(State(s): State<Arc<Server>>) -> Response {
    match &s.current().target.file {
        Some(f) => (
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            f.text.clone(),
        )
            .into_response(),
        None => no_file(),
    }
}

/// A new text for the model file: checked, and when it has no mistakes and its model builds
/// (with the server's `-D` where they still name parameters), the model from now on (200, the
/// model's JSON); else 422 with `{"errors": [{"line", "column", "end_column", "message"}],
/// "report"}` — what building the model finds (a recursion that never ends for these values,
/// an impossible argument) at the node it is about, as `nlcsg check` reports it (at line 0
/// where it names none). The file itself is not touched.
pub(super) async fn edit(State(s): State<Arc<Server>>, text: String) -> Response {
    if s.file.is_none() {
        return no_file();
    }
    let name = s.current().target.name.clone();
    let path = s
        .file
        .as_ref()
        .map_or_else(|| name.clone(), |p| p.display().to_string());
    // Checking and building run on a blocking thread, never the server's, at most
    // `MAX_CHECKS` at once: each holds its permit until it ends, even past the time limit.
    let Ok(permit) = s.checks.clone().try_acquire_owned() else {
        return refused((
            StatusCode::TOO_MANY_REQUESTS,
            format!("{MAX_CHECKS} model texts are already being checked; try again"),
        ));
    };
    let system = s.system.clone();
    let defines = s.base.defines.clone();
    let options = s.base.options();
    let job = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        // The files it uses are read beside the served file.
        let dir = std::path::Path::new(&path)
            .parent()
            .unwrap_or(std::path::Path::new(""))
            .to_path_buf();
        let (file, _warnings) = model_file::check_in(&path, &text, &dir, system.as_deref())
            .map_err(|m| {
                let report = m.report(codespan_reporting::diagnostic::Severity::Error);
                (m.in_main(), report)
            })?;
        // Built as `nlcsg check` builds it: at its defaults, and at the server's `-D` where
        // they still name parameters of the new text.
        let defines: Vec<(String, f64)> = defines
            .into_iter()
            .filter(|(n, _)| file.graph.params.iter().any(|p| &p.name == n && !p.local))
            .collect();
        let mut sets = vec![file.graph.defaults()];
        let mistakes = match file.graph.values_with(&defines) {
            Ok(v) => {
                sets.push(v);
                model_file::build_mistakes(&file, &sets, options)
            }
            Err(e) => vec![file.places.mistake(&e.into())],
        };
        if !mistakes.is_empty() {
            let m = model_file::Mistakes::new(file.sources.clone(), mistakes);
            let report = m.report(codespan_reporting::diagnostic::Severity::Error);
            return Err((m.in_main(), report));
        }
        Ok(file)
    });
    let file = match tokio::time::timeout(CHECK_TIME_LIMIT, job).await {
        Ok(Ok(Ok(done))) => done,
        Ok(Ok(Err((mistakes, report)))) => return mistakes_response(&mistakes, &report),
        Ok(Err(e)) => return refused((StatusCode::INTERNAL_SERVER_ERROR, e.to_string())),
        Err(_) => {
            let mistake = front::Diagnostic {
                line: 0,
                column: 0,
                end_column: 0,
                message: format!(
                    "checking and building the model took longer than {} s, the most the \
                     preview waits: render it with `nlcsg render`",
                    CHECK_TIME_LIMIT.as_secs()
                ),
            };
            let report = format!("error: {}\n", mistake.message);
            return mistakes_response(&[mistake], &report);
        }
    };
    let body = model_json(&s, &file.graph, &name);
    let next = Arc::new(Current {
        target: Target::of_file(name, file),
        models: Models::default(),
    });
    *s.current.write().unwrap_or_else(|e| e.into_inner()) = next;
    s.edits.fetch_add(1, Ordering::Relaxed);
    json(StatusCode::OK, body)
}

/// 422 with the mistakes and the report the command line would print.
fn mistakes_response(mistakes: &[front::Diagnostic], report: &str) -> Response {
    let errors: Vec<String> = mistakes
        .iter()
        .take(model_file::MAX_SHOWN)
        .map(|d| {
            json::object(&[
                ("line", d.line.to_string()),
                ("column", d.column.to_string()),
                ("end_column", d.end_column.to_string()),
                ("message", json::string(&d.message)),
            ])
        })
        .collect();
    json(
        StatusCode::UNPROCESSABLE_ENTITY,
        json::object(&[
            ("errors", json::array(&errors)),
            ("report", json::string(report)),
        ]),
    )
}

/// Writes `text` to the model file, the one file this server may write.
pub(super) async fn save(State(s): State<Arc<Server>>, text: String) -> Response {
    let Some(path) = s.file.clone() else {
        return no_file();
    };
    let bytes = text.len();
    match tokio::task::spawn_blocking(move || std::fs::write(&path, text)).await {
        Ok(Ok(())) => {
            s.saves.fetch_add(1, Ordering::Relaxed);
            json(
                StatusCode::OK,
                json::object(&[
                    (
                        "saved",
                        json::string(
                            &s.file
                                .as_ref()
                                .map_or(String::new(), |p| p.display().to_string()),
                        ),
                    ),
                    ("bytes", bytes.to_string()),
                ]),
            )
        }
        Ok(Err(e)) => refused((
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("cannot write the model file: {e}"),
        )),
        Err(e) => refused((StatusCode::INTERNAL_SERVER_ERROR, e.to_string())),
    }
}
