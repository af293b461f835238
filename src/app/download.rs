//! "Download results" (a robustness map's rows): in the browser a file download, natively a
//! file in the working directory. Returns a line for the status line. ("Download CSV", the
//! recorded trace, is formatted over several frames by [`super::export`], which hands its
//! parts to the same browser download.)

/// Saves a robustness map's `results.jsonl`; the message says where, or why not.
pub fn save_results(fingerprint: &str, text: &str) -> String {
    let name = format!("results-{fingerprint}.jsonl");
    match write(&name, text, "application/x-ndjson") {
        Ok(where_) => format!("saved {where_}"),
        Err(e) => format!("could not save the results: {e}"),
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn write(name: &str, csv: &str, _mime: &str) -> Result<String, String> {
    std::fs::write(name, csv).map_err(|e| e.to_string())?;
    let path = std::env::current_dir()
        .map(|d| d.join(name).display().to_string())
        .unwrap_or_else(|_| name.to_string());
    Ok(path)
}

#[cfg(target_arch = "wasm32")]
fn write(name: &str, text: &str, mime: &str) -> Result<String, String> {
    let parts = js_sys::Array::of1(&wasm_bindgen::JsValue::from_str(text));
    offer(name, &parts, mime)
}

/// Offers the strings of `parts`, joined, as a file download named `name` (a Blob URL clicked
/// through an anchor, then revoked); returns the name.
#[cfg(target_arch = "wasm32")]
pub fn offer(name: &str, parts: &js_sys::Array, mime: &str) -> Result<String, String> {
    use wasm_bindgen::JsCast;
    let err = |e: wasm_bindgen::JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(parts, &opts).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(name.to_string())
}
