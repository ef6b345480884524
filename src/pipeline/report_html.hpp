#pragma once
// report.html of `oad2d analyze`: one offline page (no network, no external files) that a
// clinician's engineer opens in a browser.
//
// Input:  the AnalyzeResult that result.json is written from (analyze.hpp), numbers shown
//         rounded as the file rounds them, so the page says what the file says; per person its
//         media (person_media.hpp): the global HumanML3D-22 joints of the motion the verdict was
//         made on, and thumbnails (JPEG bytes) with the skeleton drawn and the optical flow.
// Output: HTML with, in this order: the verdict up front (label, condition, time span,
//         explanation); per person a timeline of the judged windows coloured by label, the
//         windows' descriptions and verdicts, thumbnails, an animated 3-D skeleton viewer
//         (canvas, drag to turn) and plots of root height and horizontal speed.
// Everything the page shows is embedded: images as data: URIs, the joints as inline JSON read
// by a small script. Every text is HTML-escaped, and inline JSON has "</" broken so a
// description can never close the script element.
#include <string>

#include "oad2d/core/text_encoding.hpp"
#include "oad2d/detect/explain.hpp"
#include "oad2d/pipeline/analyze.hpp"

namespace oad2d::pipeline {

std::string render_report_html(const AnalyzeResult& result);

// render_report_html written atomically to `path`.
void write_report_html(const std::string& path, const AnalyzeResult& result);

using oad2d::base64_encode;  // core/text_encoding.hpp
// Video time as "M:SS.s" (the report's and the explanations' format; detect/explain.hpp).
using detect::clock_time;
using oad2d::html_escape;

}  // namespace oad2d::pipeline
