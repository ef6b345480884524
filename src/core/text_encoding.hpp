#pragma once
// Text encodings the HTML pages and the alert payloads share: base64 (the report's data: URIs,
// the webhook's embedded snapshot) and HTML escaping (report.html, watch's status page).
#include <string>

namespace oad2d {

// Standard base64 (RFC 4648, with padding).
std::string base64_encode(const std::string& bytes);
// & < > " ' as entities: safe in HTML text and in quoted attribute values.
std::string html_escape(const std::string& text);

}  // namespace oad2d
