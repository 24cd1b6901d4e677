// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/report_html.h"

#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/report_assets.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>

namespace colorsurf::pipeline
{

namespace
{

std::string escape(std::string_view text)
{
    std::string out;
    out.reserve(text.size());
    for (const char c : text)
        switch (c)
        {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    return out;
}

// 1234567 -> "1,234,567".
std::string count(double value)
{
    char digits[32];
    std::snprintf(digits, sizeof digits, "%.0f", std::abs(value));
    std::string s = digits, out = value < 0 ? "-" : "";
    for (std::size_t i = 0; i < s.size(); ++i)
    {
        if (i > 0 && (s.size() - i) % 3 == 0)
            out += ',';
        out += s[i];
    }
    return out;
}

// A measure with `digits` significant digits ("12.3", "0.00412").
std::string number(double value, int digits = 3)
{
    char text[48];
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    return text;
}

std::string milliseconds(double ms)
{
    return ms >= 1000 ? number(ms / 1000, 3) + " s" : number(ms, ms >= 100 ? 3 : 2) + " ms";
}

double json_number(const nlohmann::json& j, const char* key)
{
    const auto it = j.find(key);
    return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

// A script as an HTML <script> element's content: "</script" (any case) would end the element
// early, "<!--" starts the script-data escape; both are written with an escaped slash or
// bang, which JavaScript reads the same in strings and regular expressions.
std::string script_text(std::string_view js)
{
    std::string out;
    out.reserve(js.size());
    for (std::size_t i = 0; i < js.size(); ++i)
    {
        const std::string_view rest = js.substr(i);
        auto starts = [&](std::string_view word)
        {
            if (rest.size() < word.size())
                return false;
            for (std::size_t k = 0; k < word.size(); ++k)
                if (std::tolower(static_cast<unsigned char>(rest[k])) != word[k])
                    return false;
            return true;
        };
        if (starts("</script"))
        {
            out += "<\\/";
            ++i; // the '/'
            continue;
        }
        if (starts("<!--"))
        {
            out += "<\\!";
            ++i; // the '!'
            continue;
        }
        out += js[i];
    }
    return out;
}

std::string data_uri(const EncodedPicture& picture)
{
    return "data:" + picture.mime + ";base64," + base64(picture.bytes);
}

std::string figure(const ReportPicture& p)
{
    return "<figure><img alt=\"" + escape(p.title) + "\" src=\"" + data_uri(p.picture) +
           "\"><figcaption><b>" + escape(p.title) + "</b>" +
           (p.caption.empty() ? "" : "<br>" + escape(p.caption)) + "</figcaption></figure>\n";
}

// The parameters of a step as "key=value" words.
std::string parameter_list(const nlohmann::json& params)
{
    std::string out;
    if (!params.is_object())
        return out;
    for (const auto& [key, value] : params.items())
        out += (out.empty() ? "" : " ") + escape(key) + "=" +
               escape(value.is_string() ? value.get<std::string>() : value.dump());
    return out;
}

std::string steps_table(const nlohmann::json& steps)
{
    std::string out = "<table class=\"steps\"><thead><tr><th>#</th><th>step</th><th>points in</th>"
                      "<th>points out</th><th>faces out</th><th>time</th><th>parameters</th>"
                      "</tr></thead><tbody>\n";
    std::size_t i = 0;
    for (const auto& s : steps)
    {
        const std::string name = s.value("name", std::string("?"));
        out += "<tr><td>" + std::to_string(++i) + "</td><td class=\"name\">" + escape(name) +
               "</td><td>" + count(json_number(s, "input_points")) + "</td><td>" +
               count(json_number(s, "output_points")) + "</td><td>" +
               count(json_number(s, "output_faces")) + "</td><td>" +
               milliseconds(json_number(s, "ms")) + "</td><td class=\"params\">" +
               parameter_list(s.value("params", nlohmann::json::object()));
        if (const auto w = s.find("warnings"); w != s.end() && w->is_array())
            for (const auto& text : *w)
                out += "<div class=\"warning\">" +
                       escape(text.is_string() ? text.get<std::string>() : text.dump()) + "</div>";
        out += "</td></tr>\n";
    }
    return out + "</tbody></table>\n";
}

// A horizontal bar chart as inline SVG: one bar per row, its value written beside it.
std::string bar_chart(std::string_view title,
                      const std::vector<std::pair<std::string, double>>& rows,
                      const std::function<std::string(double)>& label)
{
    const double top =
        std::max_element(rows.begin(), rows.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; })
            ->second;
    constexpr int kRow = 22, kNames = 170, kBars = 360, kLabels = 110;
    const int height = static_cast<int>(rows.size()) * kRow + 30;
    std::string out = "<figure class=\"chart\"><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                      std::to_string(kNames + kBars + kLabels) + "\" height=\"" +
                      std::to_string(height) + "\" role=\"img\"><title>" + escape(title) +
                      "</title><text x=\"0\" y=\"16\" class=\"chart-title\">" + escape(title) +
                      "</text>\n";
    int y = 28;
    for (const auto& [name, value] : rows)
    {
        const double w = top > 0 ? std::max(1.0, value / top * kBars) : 1.0;
        out += "<text x=\"" + std::to_string(kNames - 6) + "\" y=\"" + std::to_string(y + 14) +
               "\" text-anchor=\"end\">" + escape(name) + "</text><rect x=\"" +
               std::to_string(kNames) + "\" y=\"" + std::to_string(y + 3) + "\" width=\"" +
               number(w, 5) + "\" height=\"" + std::to_string(kRow - 6) +
               "\" class=\"bar\"/><text x=\"" + number(kNames + w + 4, 5) + "\" y=\"" +
               std::to_string(y + 14) + "\">" + escape(label(value)) + "</text>\n";
        y += kRow;
    }
    return out + "</svg></figure>\n";
}

std::string quality_rows(const nlohmann::json& q)
{
    if (!q.is_object())
        return {};
    std::string out;
    auto row = [&](std::string_view name, const nlohmann::json* value, std::string_view what)
    {
        if (value && value->is_number())
            out += "<tr><th>" + std::string(name) + "</th><td>" + number(value->get<double>(), 4) +
                   "</td><td>" + std::string(what) + "</td></tr>\n";
    };
    auto at = [&](std::initializer_list<const char*> path) -> const nlohmann::json*
    {
        const nlohmann::json* j = &q;
        for (const char* key : path)
        {
            if (!j->is_object() || !j->contains(key))
                return nullptr;
            j = &(*j)[key];
        }
        return j;
    };
    row("Hausdorff distance", at({"hausdorff"}), "the farthest of either from the other");
    row("mean distance", at({"mean_distance"}), "over the samples of both");
    row("input to result, mean", at({"a_to_b", "mean"}),
        "how far the scan's points lie off the result");
    row("color error, mean", at({"color_error", "mean"}),
        "RGB distance (0..441) at the closest point of the result, per input point");
    row("color error, 95th percentile", at({"color_error", "p95"}), "");
    row("color error ΔE76, mean", at({"color_error_delta_e", "mean"}), "CIE76");
    return out.empty() ? out : "<table class=\"quality\">" + out + "</table>\n";
}

std::string comparison_section(const HtmlReportInput& in)
{
    if (in.comparison.empty())
        return {};
    std::string out =
        "<section id=\"comparison\"><h2>Simplification with and without color boundaries "
        "(thesis Fig 6.9)</h2>\n<p>The cleaned scan meshed whole, simplified by the chord rule "
        "without color boundaries, and with them, at the same number of kept points; each "
        "meshed, seen from the same camera and measured against the scan's points (every k-th, at "
        "most 50,000): how far they lie from the mesh, and the color error there.</p>\n";
    if (!in.comparison_pictures.empty())
    {
        out += "<div class=\"row three\">";
        for (const ReportPicture& p : in.comparison_pictures)
            out += figure(p);
        out += "</div>\n";
    }
    out += "<table class=\"steps\"><thead><tr><th></th><th>points</th><th>triangles</th>"
           "<th>tolerance S</th><th>simplify</th><th>mesh</th><th>scan to mesh: mean</th>"
           "<th>max</th><th>color error (mean, p95)</th></tr></thead><tbody>\n";
    for (const ComparedSimplification& c : in.comparison)
    {
        out += "<tr><td class=\"name\">" + escape(c.name) + "</td><td>" +
               count(double(c.state.cloud.size())) + "</td><td>" +
               count(double(c.state.face_count())) + "</td><td>" +
               (c.tolerance > 0 ? number(c.tolerance, 3) : "-") + "</td><td>" +
               (c.tolerance > 0 ? milliseconds(c.simplify_ms) : "-") + "</td><td>" +
               milliseconds(c.mesh_ms) + "</td>";
        if (c.tolerance > 0) // the complete data is the scan: nothing to measure
            out += "<td>" + number(c.error.a_to_b.mean, 3) + "</td><td>" +
                   number(c.error.a_to_b.max, 3) + "</td><td>" +
                   (c.error.color_error ? number(c.error.color_error->mean, 3) + ", " +
                                              number(c.error.color_error->p95, 3)
                                        : "-") +
                   "</td>";
        else
            out += "<td>-</td><td>-</td><td>-</td>";
        out += "</tr>\n";
    }
    return out + "</tbody></table></section>\n";
}

// The mesh of the 3D view as base64 blocks: positions (float32, about the box center),
// colors (RGB8), faces (uint32); a result with more faces than the view holds shows points.
std::string view_section(const HtmlReportInput& in)
{
    const std::string_view three = three_js(), orbit = orbit_controls_js();
    if (!in.result || in.result->empty())
        return {};
    if (three.empty() || orbit.empty())
        return "<section id=\"view\"><h2>3D view</h2><p>This colorsurf was built without "
               "three.js (Debian: libjs-three), so the report has no 3D view.</p></section>\n";
    const ScanCloud& cloud = *in.result;
    const std::size_t most = std::max<std::size_t>(1, in.view_max_faces);
    const bool faces = !in.result_faces.empty() && in.result_faces.size() <= most;
    const std::size_t step = faces ? 1 : std::max<std::size_t>(1, (cloud.size() + most - 1) / most);
    BBox box;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        box.add(cloud.world(i));
    const Vec3d center = box.center();
    // Where the view starts, about the center: the pictures' camera, else none (an iso view).
    std::string start = "null";
    if (in.camera)
    {
        const Mat4d& v = in.camera->view;
        const Eigen::Matrix3d r = v.block<3, 3>(0, 0);
        const Vec3d eye = -r.transpose() * v.block<3, 1>(0, 3);
        const Vec3d forward = -r.row(2).transpose(), up = r.row(1).transpose();
        const Vec3d target = eye + forward * std::max(forward.dot(center - eye), 1e-9);
        const double fov =
            2.0 * std::atan(1.0 / in.camera->projection(1, 1)) * 180.0 / std::numbers::pi;
        auto vec = [](const Vec3d& a)
        { return "[" + number(a.x(), 9) + "," + number(a.y(), 9) + "," + number(a.z(), 9) + "]"; };
        // A degenerate camera (one point, an empty box: no field of view to speak of) writes no
        // start: the iso view.
        if (eye.allFinite() && target.allFinite() && up.allFinite() && up.norm() > 0 &&
            std::isfinite(fov) && fov >= 1 && fov <= 170)
            start = "{eye:" + vec(eye - center) + ",target:" + vec(target - center) +
                    ",up:" + vec(up) + ",fov:" + number(fov, 6) + "}";
    }
    std::vector<float> positions;
    std::vector<std::uint8_t> colors;
    positions.reserve(cloud.size() / step * 3);
    for (std::size_t i = 0; i < cloud.size(); i += step)
    {
        const Vec3d p = cloud.world(i) - center;
        positions.insert(positions.end(), {float(p.x()), float(p.y()), float(p.z())});
        const Rgb8 c = cloud.has_colors() ? cloud.colors[i] : Rgb8{200, 200, 200};
        colors.insert(colors.end(), {c.r, c.g, c.b});
    }
    std::vector<std::uint32_t> indices;
    if (faces)
    {
        indices.reserve(in.result_faces.size() * 3);
        for (const Face& f : in.result_faces)
            indices.insert(indices.end(), f.begin(), f.end());
    }
    auto block = [](const char* id, const void* data, std::size_t bytes)
    {
        return std::string("<script type=\"application/octet-stream\" id=\"") + id + "\">" +
               base64({static_cast<const std::uint8_t*>(data), bytes}) + "</script>\n";
    };
    std::string out =
        "<section id=\"view\"><h2>3D view of the result</h2>\n<p class=\"hint\">Drag to turn, "
        "wheel to zoom, right-drag to pan. " +
        std::string(faces ? count(double(in.result_faces.size())) + " triangles, " +
                                count(double(cloud.size())) + " points."
                          : count(double(positions.size() / 3)) + " of the " +
                                count(double(cloud.size())) + " points" +
                                (in.result_faces.empty()
                                     ? "."
                                     : " (the mesh's " + count(double(in.result_faces.size())) +
                                           " triangles are more than the view holds).")) +
        "</p>\n<div class=\"toolbar\"><button id=\"view-mode\" type=\"button\">" +
        (faces ? "Show points" : "Points") +
        "</button> <button id=\"view-reset\" type=\"button\">Reset view</button></div>\n"
        "<canvas id=\"view3d\" width=\"960\" height=\"600\"></canvas>\n";
    out += block("view-positions", positions.data(), positions.size() * sizeof(float));
    out += block("view-colors", colors.data(), colors.size());
    if (faces)
        out += block("view-faces", indices.data(), indices.size() * sizeof(std::uint32_t));
    out += "<script>\n" + script_text(three) + "\n</script>\n<script>\n" + script_text(orbit) +
           "\n</script>\n";
    out += "<script>var colorsurfViewStart = " + start + ";</script>\n";
    out += R"js(<script>
(function () {
  "use strict";
  function bytes(id) {
    var el = document.getElementById(id);
    if (!el) return null;
    var s = atob(el.textContent.trim()), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
    return u;
  }
  var canvas = document.getElementById("view3d");
  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
  } catch (e) {
    canvas.insertAdjacentHTML("afterend", "<p class=\"warning\">This browser has no WebGL: no 3D view.</p>");
    window.colorsurfView = {drawn: false, reason: String(e)};
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xffffff);
  var pos = new Float32Array(bytes("view-positions").buffer);
  var col = bytes("view-colors");
  var faceBytes = bytes("view-faces");
  var geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute("color", new THREE.BufferAttribute(col, 3, true));
  if (faceBytes) {
    geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(faceBytes.buffer), 1));
    geometry.computeVertexNormals();
  }
  geometry.computeBoundingSphere();
  var radius = geometry.boundingSphere.radius || 1;
  var scene = new THREE.Scene();
  var mesh = faceBytes ? new THREE.Mesh(geometry, new THREE.MeshLambertMaterial(
      {vertexColors: THREE.VertexColors, side: THREE.DoubleSide})) : null;
  var points = new THREE.Points(geometry, new THREE.PointsMaterial(
      {vertexColors: THREE.VertexColors, size: 2, sizeAttenuation: false}));
  if (mesh) scene.add(mesh); else scene.add(points);
  var camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, radius / 100, radius * 100);
  scene.add(camera);
  scene.add(new THREE.AmbientLight(0xffffff, 0.35));
  var light = new THREE.DirectionalLight(0xffffff, 0.75);
  light.position.set(0, 0, 1);
  camera.add(light);
  var start = window.colorsurfViewStart;
  // OrbitControls turns about the camera's up as it is when they are made.
  if (start) camera.up.set(start.up[0], start.up[1], start.up[2]); else camera.up.set(0, 0, 1);
  var controls = new THREE.OrbitControls(camera, canvas);
  function reset() {
    if (start) {
      camera.fov = start.fov;
      camera.updateProjectionMatrix();
      camera.up.set(start.up[0], start.up[1], start.up[2]);
      camera.position.set(start.eye[0], start.eye[1], start.eye[2]);
      controls.target.set(start.target[0], start.target[1], start.target[2]);
    } else {
      var d = radius / Math.sin(20 * Math.PI / 180) * 1.05;
      camera.up.set(0, 0, 1);
      camera.position.set(-d * 0.55, -d * 0.7, d * 0.45);
      controls.target.set(0, 0, 0);
    }
    controls.update();
  }
  function draw() { renderer.render(scene, camera); }
  controls.addEventListener("change", draw);
  document.getElementById("view-reset").addEventListener("click", function () { reset(); draw(); });
  var modeButton = document.getElementById("view-mode");
  modeButton.addEventListener("click", function () {
    if (!mesh) return;
    var showMesh = points.parent === scene;
    scene.remove(showMesh ? points : mesh);
    scene.add(showMesh ? mesh : points);
    modeButton.textContent = showMesh ? "Show points" : "Show mesh";
    draw();
  });
  reset();
  draw();
  window.colorsurfView = {drawn: true, renderer: renderer};
})();
</script>
)js";
    return out + "</section>\n";
}

// What "#selftest" checks, written as JSON into #selftest once the page settled.
constexpr std::string_view kSelfTest = R"js(<script>
(function () {
  "use strict";
  var errors = [];
  window.addEventListener("error", function (e) { errors.push(String(e.message)); });
  var consoleError = console.error;
  console.error = function () {
    errors.push(Array.prototype.join.call(arguments, " "));
    consoleError.apply(console, arguments);
  };
  if (location.hash !== "#selftest") return;
  window.addEventListener("load", function () {
    setTimeout(function () {
      var images = document.images, loaded = 0;
      for (var i = 0; i < images.length; ++i)
        if (images[i].complete && images[i].naturalWidth > 0) ++loaded;
      var external = [];
      document.querySelectorAll("[src],[href]").forEach(function (el) {
        var url = el.getAttribute("src") || el.getAttribute("href");
        if (url && !/^(data:|#)/.test(url)) external.push(url);
      });
      performance.getEntriesByType("resource").forEach(function (r) {
        if (!/^data:/.test(r.name)) external.push(r.name);
      });
      var canvas = {present: false};
      var view = window.colorsurfView;
      if (view && view.drawn) {
        var gl = view.renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
        var px = new Uint8Array(w * h * 4), drawn = 0;
        gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
        for (var k = 0; k < px.length; k += 4)
          if (px[k] < 250 || px[k + 1] < 250 || px[k + 2] < 250) ++drawn;
        canvas = {present: true, width: w, height: h, drawn_pixels: drawn};
      } else if (document.getElementById("view3d")) {
        canvas = {present: true, drawn_pixels: 0, reason: view ? view.reason : "not drawn"};
      }
      var rows = document.querySelectorAll("#steps table.steps tbody tr").length;
      document.getElementById("selftest").textContent = JSON.stringify({
        images: images.length, images_loaded: loaded, external: external, errors: errors,
        canvas: canvas, step_rows: rows});
    }, 200);
  });
})();
</script>
)js";

constexpr std::string_view kStyle = R"css(<style>
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px auto; max-width: 1240px; color: #222; padding: 0 16px; }
h1 { font-size: 22px; margin-bottom: 4px; } h2 { font-size: 18px; margin-top: 32px; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 8px 0; } th, td { padding: 3px 8px; border-bottom: 1px solid #eee; text-align: right; vertical-align: top; }
th { background: #f4f4f4; } td.name, td.params, table.quality td:last-child { text-align: left; }
td.params { font: 12px ui-monospace, monospace; color: #555; max-width: 420px; }
.warning { color: #a40; font-weight: 600; }
figure { margin: 6px; display: inline-block; vertical-align: top; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 12px; color: #444; max-width: 600px; }
.row { display: flex; flex-wrap: wrap; } .row figure { flex: 1 1 0; min-width: 260px; }
.pair { display: grid; grid-template-columns: 160px 1fr 1fr; gap: 6px; align-items: start; margin: 6px 0; }
.pair h3 { font-size: 14px; margin: 8px 0; }
.bar { fill: #4a7ab5; } .chart-title { font-weight: 600; } svg text { font-size: 12px; }
canvas#view3d { width: 100%; max-width: 960px; border: 1px solid #ddd; display: block; }
.hint { color: #555; } .toolbar { margin: 6px 0; }
pre { background: #f7f7f7; padding: 8px; overflow: auto; font-size: 12px; }
</style>
)css";

} // namespace

Camera report_camera(const ScanCloud& scan, int width, int height)
{
    if (const std::optional<SensorView> sensor = scanner_view(scan, width, height))
        return sensor->camera;
    const ViewAxes axes = view_axes(ViewPreset::Iso);
    return fit_camera(bounding_box(scan), width, height, 45.0, axes.direction, axes.up);
}

std::string base64(std::span<const std::uint8_t> bytes)
{
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 3 <= bytes.size(); i += 3)
    {
        const std::uint32_t v =
            (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
        out += kAlphabet[v >> 18];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
        out += kAlphabet[v & 63];
    }
    if (const std::size_t rest = bytes.size() - i; rest > 0)
    {
        const std::uint32_t v =
            (std::uint32_t(bytes[i]) << 16) | (rest == 2 ? std::uint32_t(bytes[i + 1]) << 8 : 0);
        out += kAlphabet[v >> 18];
        out += kAlphabet[(v >> 12) & 63];
        out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

nlohmann::json to_json(const std::vector<ComparedSimplification>& columns)
{
    nlohmann::json out = nlohmann::json::array();
    for (const ComparedSimplification& c : columns)
        out.push_back({{"name", c.name},
                       {"points", c.state.cloud.size()},
                       {"faces", c.state.face_count()},
                       {"tolerance", c.tolerance},
                       {"simplify_ms", c.simplify_ms},
                       {"mesh_ms", c.mesh_ms},
                       {"against_scan", c.tolerance > 0 ? to_json(c.error) : nlohmann::json()}});
    return out;
}

std::string report_html(const HtmlReportInput& in)
{
    // A report that is no object (none given) shows as one of no step.
    static const nlohmann::json kEmpty = nlohmann::json::object();
    const nlohmann::json& r = in.report.is_object() ? in.report : kEmpty;
    const nlohmann::json steps = r.value("steps", nlohmann::json::array());
    std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
                      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                      "<title>" +
                      escape(in.title) + "</title>\n";
    out += kStyle;
    out += kSelfTest;
    out += "</head><body>\n<h1>" + escape(in.title) + "</h1>\n<p>" +
           count(json_number(r, "input_points")) + " input points → " +
           count(json_number(r, "output_points")) + " points, " +
           count(json_number(r, "output_faces")) + " triangles in " +
           milliseconds(json_number(r, "ms")) + " (" + std::to_string(steps.size()) +
           " steps).</p>\n";
    if (const auto w = r.find("warnings"); w != r.end() && w->is_array())
        for (const auto& text : *w)
            out += "<p class=\"warning\">" +
                   escape(text.is_string() ? text.get<std::string>() : text.dump()) + "</p>\n";

    out += "<section id=\"overview\"><h2>Input and result</h2>\n";
    if (in.input_picture || in.result_picture)
    {
        out += "<div class=\"row\">";
        if (in.input_picture)
            out += figure(*in.input_picture);
        if (in.result_picture)
            out += figure(*in.result_picture);
        out += "</div>\n";
    }
    else if (!in.no_pictures_reason.empty())
        out += "<p class=\"hint\">No pictures: " + escape(in.no_pictures_reason) + ".</p>\n";
    if (const std::string q = quality_rows(r.value("quality", nlohmann::json())); !q.empty())
        out += "<h3>The result against the input scan</h3>\n" + q;
    out += "</section>\n";

    out += "<section id=\"steps\"><h2>Steps</h2>\n" + steps_table(steps) + "</section>\n";

    if (!steps.empty())
    {
        std::vector<std::pair<std::string, double>> times, points;
        for (const auto& s : steps)
        {
            const std::string name = s.value("name", std::string("?"));
            times.emplace_back(name, json_number(s, "ms"));
            points.emplace_back(name, json_number(s, "output_points"));
        }
        out += "<section id=\"plots\"><h2>Counts and times</h2>\n<div class=\"row\">" +
               bar_chart("time per step", times, [](double ms) { return milliseconds(ms); }) +
               bar_chart("points after each step", points, [](double n) { return count(n); }) +
               "</div></section>\n";
    }

    if (!in.step_pictures.empty())
    {
        out += "<section id=\"step-pictures\"><h2>Each step, before and after</h2>\n<p "
               "class=\"hint\">From the same camera.</p>\n";
        for (const StepPictures& p : in.step_pictures)
        {
            const std::string name =
                p.step < steps.size() ? steps[p.step].value("name", std::string("?")) : "?";
            out += "<div class=\"pair\"><h3>" + escape(name) + "</h3>" + figure(p.before) +
                   figure(p.after) + "</div>\n";
        }
        out += "</section>\n";
    }

    if (const auto lod = r.find("lod"); lod != r.end() && lod->is_array() && !lod->empty())
    {
        out += "<section id=\"lod\"><h2>Levels of detail</h2>\n<table class=\"steps\"><thead><tr>"
               "<th>level</th><th>share of the faces</th><th>points</th><th>triangles</th>"
               "<th>time</th><th>mean distance</th><th>color error</th></tr></thead><tbody>\n";
        std::size_t k = 0;
        for (const auto& level : *lod)
        {
            const nlohmann::json q = level.value("quality", nlohmann::json::object());
            const nlohmann::json color = q.value("color_error", nlohmann::json());
            out +=
                "<tr><td>" + std::to_string(++k) + "</td><td>" +
                number(json_number(level, "ratio"), 3) + "</td><td>" +
                count(json_number(level, "output_points")) + "</td><td>" +
                count(json_number(level, "output_faces")) + "</td><td>" +
                milliseconds(json_number(level, "ms")) + "</td><td>" +
                (q.contains("mean_distance") ? number(json_number(q, "mean_distance"), 3) : "-") +
                "</td><td>" + (color.is_object() ? number(json_number(color, "mean"), 3) : "-") +
                "</td></tr>\n";
        }
        out += "</tbody></table></section>\n";
    }
    out += comparison_section(in);
    out += view_section(in);
    if (const auto p = r.find("pipeline"); p != r.end())
        out += "<section id=\"pipeline\"><h2>The pipeline file of this run</h2>\n<p "
               "class=\"hint\">colorsurf process --pipeline FILE with this content repeats the "
               "run.</p>\n<pre>" +
               escape(p->dump(2)) + "</pre></section>\n";
    out += "<pre id=\"selftest\" hidden></pre>\n</body></html>\n";
    return out;
}

} // namespace colorsurf::pipeline
