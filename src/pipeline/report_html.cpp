#include "oad2d/pipeline/report_html.hpp"

#include "oad2d/core/text_encoding.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/detect/verdict_json.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/skeleton/joint_sets.hpp"

namespace oad2d::pipeline {
namespace {

constexpr int kJoints = skeleton::kHumanML3DJoints;

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Numbers as result.json rounds them (verdict_json.hpp), so the page says what the file says.
double shown_time(double s) { return detect::round_time(s); }
// A probability with two decimals; "–" where there is none (the LLM gives none).
std::string shown_probability(double p) {
  return std::isfinite(p) ? fmt(detect::round_probability(p), 2) : std::string("–");
}

// Colours of the three labels; the same in the timeline, the table and the banner.
std::string label_class(const std::string& label) {
  if (label == "abnormal") return "abn";
  if (label == "normal") return "nor";
  return "unk";
}

std::string condition_words(const detect::Verdict& v) {
  return v.condition.empty() ? "" : detect::readable_class(v.condition);
}

// JSON placed inside <script type="application/json">: "</" would end the element.
std::string script_safe_json(const nlohmann::json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

const char* kStyle = R"CSS(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;background:#f4f5f7;color:#1d2330}
main{max-width:1100px;margin:0 auto;padding:18px 22px 40px}
h1{font-size:20px;margin:4px 0 14px;font-weight:600}
h2{font-size:17px;margin:26px 0 8px}
h3{font-size:14px;margin:16px 0 6px;color:#465063;text-transform:uppercase;letter-spacing:.04em}
.banner{border-radius:10px;padding:16px 20px;color:#fff;margin-bottom:10px}
.banner .big{font-size:26px;font-weight:700}
.banner .sub{font-size:15px;margin-top:6px;line-height:1.45}
.banner.abn{background:#c62828}.banner.nor{background:#2e7d32}.banner.unk{background:#616a7b}
.meta{font-size:12.5px;color:#5b6475;line-height:1.6}
.card{background:#fff;border-radius:10px;padding:12px 18px 16px;margin-top:16px;box-shadow:0 1px 3px rgba(0,0,0,.08)}
.pill{display:inline-block;border-radius:10px;padding:1px 9px;font-size:12px;font-weight:600;color:#fff}
.pill.abn{background:#c62828}.pill.nor{background:#2e7d32}.pill.unk{background:#7b8494}
table{border-collapse:collapse;width:100%;font-size:13px}
th{text-align:left;color:#5b6475;font-weight:600;border-bottom:1px solid #dde1e8;padding:5px 6px}
td{border-bottom:1px solid #eef0f4;padding:5px 6px;vertical-align:top}
tr.abn td{background:#fdecec}
.thumbs{display:flex;flex-wrap:wrap;gap:8px}
.thumbs figure{margin:0;font-size:11.5px;color:#5b6475;text-align:center}
.thumbs img{height:120px;border-radius:4px;display:block;border:1px solid #dde1e8}
.row{display:flex;gap:18px;flex-wrap:wrap;align-items:flex-start}
canvas{background:#fbfcfd;border:1px solid #dde1e8;border-radius:6px;cursor:grab}
.ctl{font-size:12.5px;margin-top:4px;display:flex;gap:8px;align-items:center}
svg text{font-family:inherit}
)CSS";

// The 3-D viewer: orthographic projection of the joints with yaw (drag) and a fixed pitch,
// a floor grid, the root's path on the floor, play/pause and a time slider.
const char* kViewerScript = R"JS(
(function(){
const PARENTS=[-1,0,0,0,1,2,3,4,5,6,7,8,9,9,9,12,13,14,16,17,18,19];
const LEFT=new Set([1,4,7,10,13,16,18,20]);
document.querySelectorAll('.viewer').forEach(function(box){
  const data=JSON.parse(box.querySelector('script').textContent);
  const J=data.joints, T=J.length/66|0, fps=data.fps, t0=data.start_s;
  const cv=box.querySelector('canvas'), g=cv.getContext('2d');
  const slider=box.querySelector('input'), label=box.querySelector('.tlabel'), btn=box.querySelector('button');
  if(T<1){label.textContent='no motion';return;}
  let minx=1e9,maxx=-1e9,minz=1e9,maxz=-1e9,maxy=0;
  for(let i=0;i<J.length;i+=3){minx=Math.min(minx,J[i]);maxx=Math.max(maxx,J[i]);
    maxy=Math.max(maxy,J[i+1]);minz=Math.min(minz,J[i+2]);maxz=Math.max(maxz,J[i+2]);}
  const cx=(minx+maxx)/2, cz=(minz+maxz)/2;
  const span=Math.max(maxx-minx,maxz-minz,maxy,1.0)+0.6;
  let yaw=0.6, pitch=0.35, frame=0, playing=true, drag=null;
  function proj(x,y,z){const dx=x-cx,dz=z-cz;
    const xr=Math.cos(yaw)*dx-Math.sin(yaw)*dz, zr=Math.sin(yaw)*dx+Math.cos(yaw)*dz;
    const yr=y*Math.cos(pitch)-zr*Math.sin(pitch);
    const s=cv.width/span*0.9; return [cv.width/2+xr*s, cv.height*0.78-yr*s];}
  function draw(){
    g.clearRect(0,0,cv.width,cv.height);
    g.strokeStyle='#e1e5ec';g.lineWidth=1;
    const h=span/2, step=span>4?1:0.5;
    for(let a=-h;a<=h+1e-6;a+=step){
      let p=proj(cx+a,0,cz-h),q=proj(cx+a,0,cz+h);g.beginPath();g.moveTo(p[0],p[1]);g.lineTo(q[0],q[1]);g.stroke();
      p=proj(cx-h,0,cz+a);q=proj(cx+h,0,cz+a);g.beginPath();g.moveTo(p[0],p[1]);g.lineTo(q[0],q[1]);g.stroke();}
    g.strokeStyle='#9aa5b8';g.beginPath();
    for(let t=0;t<T;t++){const p=proj(J[t*66],0,J[t*66+2]);if(t)g.lineTo(p[0],p[1]);else g.moveTo(p[0],p[1]);}
    g.stroke();
    const b=frame*66;g.lineWidth=3;g.lineCap='round';
    for(let j=1;j<22;j++){const p=PARENTS[j];
      const a=proj(J[b+3*j],J[b+3*j+1],J[b+3*j+2]), c=proj(J[b+3*p],J[b+3*p+1],J[b+3*p+2]);
      g.strokeStyle=LEFT.has(j)?'#1e6fd9':(j<=3||j==6||j==9||j==12||j==15?'#39424f':'#d63a3a');
      g.beginPath();g.moveTo(a[0],a[1]);g.lineTo(c[0],c[1]);g.stroke();}
    const hd=proj(J[b+45],J[b+46],J[b+47]);g.fillStyle='#39424f';g.beginPath();g.arc(hd[0],hd[1],5,0,7);g.fill();
    slider.value=frame; label.textContent='t = '+(t0+frame/fps).toFixed(2)+' s';
  }
  slider.max=T-1;
  slider.oninput=function(){frame=+slider.value;playing=false;btn.textContent='play';draw();};
  btn.onclick=function(){playing=!playing;btn.textContent=playing?'pause':'play';};
  cv.onmousedown=function(e){drag=[e.clientX,e.clientY,yaw,pitch];cv.style.cursor='grabbing';};
  window.addEventListener('mouseup',function(){drag=null;cv.style.cursor='grab';});
  window.addEventListener('mousemove',function(e){if(!drag)return;
    yaw=drag[2]+(e.clientX-drag[0])*0.01;pitch=Math.max(-0.2,Math.min(1.4,drag[3]+(e.clientY-drag[1])*0.01));draw();});
  let last=performance.now();
  function tick(now){if(playing&&now-last>=1000/fps){frame=(frame+1)%T;last=now;draw();}requestAnimationFrame(tick);}
  draw();requestAnimationFrame(tick);
});
})();
)JS";

std::string timeline_svg(const std::vector<detect::WindowVerdict>& windows, double t_begin, double t_end,
                         double video_end) {
  const double width = 1040, height = 58, left = 6, right = 6, bar_y = 8, bar_h = 30;
  const double t0 = 0, t1 = std::max({video_end, t_end, 1e-3});
  auto x_of = [&](double t) { return left + (t - t0) / (t1 - t0) * (width - left - right); };
  std::ostringstream s;
  s << "<svg viewBox='0 0 " << width << ' ' << height << "' width='100%' role='img' aria-label='timeline'>";
  s << "<rect x='" << left << "' y='" << bar_y << "' width='" << width - left - right << "' height='" << bar_h
    << "' fill='#eef0f4' rx='4'/>";
  // The span in which the person was followed.
  s << "<rect x='" << fmt(x_of(t_begin), 1) << "' y='" << bar_y << "' width='"
    << fmt(std::max(1.0, x_of(t_end) - x_of(t_begin)), 1) << "' height='" << bar_h
    << "' fill='#dfe4ec' rx='4'/>";
  for (const auto& w : windows) {
    const double a = shown_time(w.start_s), b = shown_time(w.end_s);
    const std::string label = detect::label_or_unknown(w.verdict.label);
    const char* colour = label == "abnormal" ? "#d84343" : label == "normal" ? "#43a047" : "#9aa3b2";
    s << "<rect x='" << fmt(x_of(a), 1) << "' y='" << bar_y + 2 << "' width='"
      << fmt(std::max(1.5, x_of(b) - x_of(a) - 1.5), 1) << "' height='" << bar_h - 4 << "' fill='" << colour
      << "' rx='3'><title>" << html_escape(clock_time(a) + "–" + clock_time(b) + "  " + label + ": " + w.description)
      << "</title></rect>";
    if (x_of(b) - x_of(a) > 70) {
      std::string text = label == "abnormal" ? condition_words(w.verdict) : label;
      if (text.empty()) text = label;
      s << "<text x='" << fmt(x_of(a) + 5, 1) << "' y='" << bar_y + 20 << "' font-size='12' fill='#fff'>"
        << html_escape(text) << "</text>";
    }
  }
  // Ticks every "nice" step of seconds.
  const double steps[] = {1, 2, 5, 10, 15, 30, 60, 120, 300, 600};
  double step = 600;
  for (double c : steps)
    if ((t1 - t0) / c <= 12) {
      step = c;
      break;
    }
  for (double t = 0; t <= t1 + 1e-9; t += step)
    s << "<text x='" << fmt(x_of(t), 1) << "' y='" << height - 4 << "' font-size='11' fill='#5b6475' text-anchor='"
      << (t == 0 ? "start" : "middle") << "'>" << clock_time(t) << "</text>";
  s << "</svg>";
  return s.str();
}

std::string line_plot_svg(const std::vector<double>& t, const std::vector<double>& v, const std::string& title,
                          const std::string& unit, const std::vector<detect::WindowVerdict>& windows) {
  const double width = 500, height = 170, left = 44, right = 10, top = 22, bottom = 26;
  std::ostringstream s;
  s << "<svg viewBox='0 0 " << width << ' ' << height << "' width='" << width << "' role='img' aria-label='"
    << html_escape(title) << "'>";
  s << "<text x='" << left << "' y='14' font-size='12.5' fill='#1d2330' font-weight='600'>" << html_escape(title)
    << " (" << html_escape(unit) << ")</text>";
  if (t.size() < 2) {
    s << "<text x='" << left << "' y='80' font-size='12' fill='#5b6475'>too short to plot</text></svg>";
    return s.str();
  }
  double vmin = 0, vmax = 1e-6;
  for (double x : v)
    if (std::isfinite(x)) vmax = std::max(vmax, x), vmin = std::min(vmin, x);
  vmax *= 1.08;
  const double ta = t.front(), tb = std::max(t.back(), ta + 1e-3);
  auto X = [&](double x) { return left + (x - ta) / (tb - ta) * (width - left - right); };
  auto Y = [&](double y) { return top + (1 - (y - vmin) / (vmax - vmin)) * (height - top - bottom); };
  for (const auto& w : windows)
    if (w.verdict.label == "abnormal") {
      const double a = std::max(ta, shown_time(w.start_s)), b = std::min(tb, shown_time(w.end_s));
      if (b > a)
        s << "<rect x='" << fmt(X(a), 1) << "' y='" << top << "' width='" << fmt(X(b) - X(a), 1) << "' height='"
          << height - top - bottom << "' fill='#fbe0e0'/>";
    }
  for (int i = 0; i <= 4; ++i) {
    const double y = vmin + (vmax - vmin) * i / 4;
    s << "<line x1='" << left << "' x2='" << width - right << "' y1='" << fmt(Y(y), 1) << "' y2='" << fmt(Y(y), 1)
      << "' stroke='#e6e9ef'/><text x='" << left - 5 << "' y='" << fmt(Y(y) + 4, 1)
      << "' font-size='10.5' fill='#5b6475' text-anchor='end'>" << fmt(y, 2) << "</text>";
  }
  for (int i = 0; i <= 4; ++i) {
    const double x = ta + (tb - ta) * i / 4;
    s << "<text x='" << fmt(X(x), 1) << "' y='" << height - 8 << "' font-size='10.5' fill='#5b6475' text-anchor='middle'>"
      << fmt(x, 1) << " s</text>";
  }
  s << "<polyline fill='none' stroke='#1e6fd9' stroke-width='1.8' points='";
  for (std::size_t i = 0; i < t.size(); ++i)
    if (std::isfinite(v[i])) s << fmt(X(t[i]), 1) << ',' << fmt(Y(v[i]), 1) << ' ';
  s << "'/></svg>";
  return s.str();
}

// Thumbnails, the 3-D viewer and the root plots of a person.
void person_media_section(std::ostringstream& h, const ReportPersonMedia& m,
                          const std::vector<detect::WindowVerdict>& windows) {
  const ReportPersonMedia* media = &m;
  if (!media->thumbnails.empty()) {
    h << "<h3>Frames (skeleton | optical flow)</h3><div class='thumbs'>";
    for (const auto& th : media->thumbnails)
      h << "<figure><img alt='frame at " << clock_time(th.time_s) << "' src='data:image/jpeg;base64,"
        << base64_encode(th.jpeg) << "'/><figcaption>" << clock_time(th.time_s) << "</figcaption></figure>";
    h << "</div>";
  }
  const std::size_t frames = media->joints.size() / (kJoints * 3);
  if (frames > 0) {
    const RootSeries series = root_series(*media);
    h << "<h3>Motion</h3><div class='row'><div class='viewer'><canvas width='400' height='340'></canvas>"
         "<div class='ctl'><button type='button'>pause</button><input type='range' min='0' value='0' "
         "style='width:250px'><span class='tlabel'></span></div><script type='application/json'>";
    nlohmann::json data{{"fps", media->fps}, {"start_s", media->start_s}};
    nlohmann::json joints = nlohmann::json::array();
    for (float v : media->joints) joints.push_back(std::round(v * 1000.0f) / 1000.0f);
    data["joints"] = std::move(joints);
    h << script_safe_json(data) << "</script></div><div>"
      << line_plot_svg(series.time_s, series.height_m, "Root height", "m", windows)
      << line_plot_svg(series.time_s, series.speed_mps, "Horizontal speed", "m/s", windows) << "</div></div>";
  }
}


void person_section(std::ostringstream& h, const PersonResult& person, double video_end) {
  const detect::PersonVerdict& pv = person.verdict;
  const detect::Verdict& verdict = pv.verdict;
  const std::vector<detect::WindowVerdict>& windows = pv.windows;
  const std::string label = detect::label_or_unknown(verdict.label);
  h << "<section class='card'><h2>Person #" << person.id << " <span class='pill " << label_class(label) << "'>"
    << html_escape(label) << (condition_words(verdict).empty() ? "" : ": " + html_escape(condition_words(verdict)))
    << "</span></h2>";
  h << "<div class='meta'>seen " << clock_time(shown_time(person.first_s)) << " – " << clock_time(shown_time(person.last_s))
    << " · " << person.frames_seen << " frames";
  h << " · " << fmt(100 * detect::round_probability(person.inferred_joint_fraction), 1) << " % of joints inferred (occlusion)";
  if (std::isfinite(verdict.confidence)) h << " · confidence " << shown_probability(verdict.confidence);
  if (pv.event)
    h << " · pelvis drop " << clock_time(shown_time(pv.event->start_s)) << "–" << clock_time(shown_time(pv.event->end_s));
  h << "</div>";
  if (!verdict.explanation.empty()) h << "<p>" << html_escape(verdict.explanation) << "</p>";
  if (!person.message().empty()) h << "<p class='meta'>" << html_escape(person.message()) << "</p>";

  h << "<h3>Timeline</h3>" << timeline_svg(windows, shown_time(person.first_s), shown_time(person.last_s), video_end);

  if (!windows.empty()) {
    h << "<h3>Windows</h3><table><tr><th>time</th><th>what the motion looks like</th><th>verdict</th>"
         "<th>conf.</th><th>why</th></tr>";
    for (const auto& w : windows) {
      const std::string wl = detect::label_or_unknown(w.verdict.label);
      h << "<tr class='" << (wl == "abnormal" ? "abn" : "") << "'><td>" << clock_time(shown_time(w.start_s)) << "–"
        << clock_time(shown_time(w.end_s)) << "</td><td>" << html_escape(w.description) << "</td><td><span class='pill "
        << label_class(wl) << "'>" << html_escape(wl) << "</span> " << html_escape(condition_words(w.verdict)) << "</td><td>"
        << shown_probability(w.verdict.confidence) << "</td><td>" << html_escape(w.verdict.explanation) << "</td></tr>";
    }
    h << "</table>";
  }
  person_media_section(h, person.media, windows);
  h << "</section>";
}

}  // namespace


namespace {

// The banner: the scene's verdict, the person it stands on, its span, confidence and words.
void banner(std::ostringstream& h, const AnalyzeResult& r) {
  const detect::Verdict& v = r.verdict.verdict;
  const std::string label = detect::label_or_unknown(v.label);
  std::string headline = label == "abnormal" ? "Abnormal behaviour" : label == "normal" ? "Normal daily behaviour" : "No verdict";
  if (label == "abnormal" && !condition_words(v).empty()) headline += ": " + condition_words(v);
  h << "<div class='banner " << label_class(label) << "'><div class='big'>" << html_escape(headline) << "</div><div class='sub'>";
  if (r.verdict.person) {
    const PersonResult& p = r.people[*r.verdict.person];
    h << "Person #" << p.id << " · ";
    if (p.verdict.verdict.label == "abnormal")
      h << clock_time(shown_time(p.verdict.start_s)) << " – " << clock_time(shown_time(p.verdict.end_s)) << " · ";
  }
  if (std::isfinite(v.confidence)) h << "confidence " << shown_probability(v.confidence) << "<br>";
  h << html_escape(v.explanation.empty() ? r.message : v.explanation) << "</div></div>";
}

}  // namespace

std::string render_report_html(const AnalyzeResult& r) {
  const double video_end = shown_time(r.video.duration_s);
  const std::string label = detect::label_or_unknown(r.verdict.verdict.label);
  std::ostringstream h;
  h << "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><meta name='viewport' "
       "content='width=device-width,initial-scale=1'><title>oad2d report — "
    << html_escape(r.video.path.empty() ? "video" : r.video.path) << "</title><style>" << kStyle
    << "</style></head><body><main>";
  h << "<h1>oad2d · " << html_escape(r.video.path.empty() ? "video" : r.video.path) << "</h1>";
  banner(h, r);
  h << "<div class='meta'>" << r.video.width << "×" << r.video.height << " · " << fmt(r.video.fps, 2) << " fps · "
    << r.video.frames << " frames · " << clock_time(video_end) << " · " << r.people.size()
    << (r.people.size() == 1 ? " person" : " people") << " found";
  h << " · detector: " << html_escape(r.answered_backend());
  h << " · analysed at " << fmt(std::round(r.timing.fps * 10) / 10, 1) << " frames/s";
  h << "</div>";
  if (!r.message.empty() && label != "unknown") h << "<p class='meta'>" << html_escape(r.message) << "</p>";

  for (const auto& person : r.people) person_section(h, person, video_end);

  h << "<section class='card'><h3>Models</h3><table>";
  auto models = r.models();
  std::sort(models.begin(), models.end());  // by name: a reader scans for one
  for (const auto& [name, what] : models)
    h << "<tr><td>" << html_escape(name) << "</td><td>" << html_escape(what) << "</td></tr>";
  h << "</table></section>";
  h << "<p class='meta'>Generated by oad2d " << html_escape(OAD2D_VERSION) << ". "
    << "A screening aid: it describes what the motion looks like; it is not a diagnosis.</p>";
  h << "</main><script>" << kViewerScript << "</script></body></html>\n";
  return h.str();
}

void write_report_html(const std::string& path, const AnalyzeResult& result) {
  write_file_atomic(path, render_report_html(result));
}

}  // namespace oad2d::pipeline
