// The fixed head of report.html: CSS and the self-check script the headless-browser test reads
// (tests/report/test_browser.cpp). Kept apart so the steps stay readable; step_html.cpp writes it.
#include "run.h"

namespace isd::report::detail {

const char* const kHtmlHead = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>isd reproduce — Feng et al. 2025, nonlinear-stiffness ISD suspensions</title>
<style>
body{font-family:system-ui,-apple-system,"DejaVu Sans",sans-serif;max-width:1240px;margin:2em auto;padding:0 1.2em;color:#222;line-height:1.45}
h1{font-size:1.6em;border-bottom:2px solid #1f77b4;padding-bottom:.2em}h2{margin-top:2em;color:#1f4e79;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.86em;margin:.6em 0;display:block;overflow-x:auto}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right;white-space:nowrap}thead th{background:#eef3f8;text-align:center}
tbody th{text-align:left;background:#fafafa}caption{text-align:left;font-weight:600;padding:.3em 0}
figure{margin:1.2em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:.9em;color:#444}
.findings li{margin:.4em 0}.meta{font-size:.85em;color:#555}a.csv{font-weight:normal;font-size:.85em}
code{background:#f3f3f3;padding:0 .25em}
</style>
<script>
// Self-check for headless browsers (tests/report): record script errors and broken images in
// attributes on <html>, which `chromium --dump-dom` shows.
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message || e)); }, true);
window.addEventListener('load', function () {
  var imgs = document.images, bad = 0;
  for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) ++bad;
  var r = document.documentElement;
  r.setAttribute('data-images', String(imgs.length));
  r.setAttribute('data-broken-images', String(bad));
  r.setAttribute('data-js-errors', String(window.__errors.length));
  r.setAttribute('data-status', bad === 0 && window.__errors.length === 0 ? 'ok' : 'error');
});
</script>
</head><body>
)";

}  // namespace isd::report::detail
