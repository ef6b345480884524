#pragma once
// OpenAI-compatible chat client: POST {base}/v1/chat/completions over HTTP or HTTPS
// (cpp-httplib; llama.cpp server, Ollama, vLLM and hosted APIs speak it).
//
// Request: {"model", "messages": [{"role", "content"}...], "temperature", "max_tokens", "seed"}
// with "Authorization: Bearer KEY" when a key is set. Reply: choices[0].message.content.
//
// Base URL: "http[s]://host[:port][/prefix]"; a trailing "/v1" or "/v1/chat/completions" is
// accepted and not doubled. Options left empty are read from OAD2D_LLM_URL,
// OAD2D_LLM_MODEL and OAD2D_LLM_API_KEY (apply_llm_environment).
//
// Failure handling: a refused connection, a timeout, HTTP 429 and 5xx are retried up to
// max_retries times, sleeping backoff_s · 2^attempt (capped at 8 s) between tries; other 4xx,
// a body that is not JSON or has no choices[0].message.content fail at once. Every failure
// throws LlmError whose message names the URL, the attempts and the last cause.
// At most max_concurrency requests are in flight per client (chat() may be called from many
// threads; chat_batch() runs a list with that many threads).
//
// Cache (cache_dir non-empty): CACHE/<16 hex digits>.json = {"request": ..., "content": ...},
// keyed by the FNV-1a 64-bit hash of the canonical request (model, messages, temperature,
// max_tokens, seed — not the URL or key), written atomically; a hit whose stored request differs
// (a hash collision) is ignored. So re-running an evaluation is free and gives the same answers.
//
//   oad2d::detect::LlmOptions o;  oad2d::detect::apply_llm_environment(o);
//   oad2d::detect::LlmClient c(o);
//   auto r = c.chat({{"system", "..."}, {"user", "..."}});   // r.content, r.cached
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "oad2d/core/error.hpp"

namespace oad2d::detect {

struct LlmOptions {
  std::string url;      // base URL; "" = $OAD2D_LLM_URL
  std::string model;    // "" = $OAD2D_LLM_MODEL, else "default"
  std::string api_key;  // "" = $OAD2D_LLM_API_KEY (may stay empty: no Authorization header)
  double connect_timeout_s = 5;
  double read_timeout_s = 60;
  int max_retries = 2;
  double backoff_s = 0.5;
  int max_concurrency = 4;
  std::string cache_dir;  // "" = no cache
  double temperature = 0;
  int max_tokens = 256;
  std::uint64_t seed = 1;
};

// Fills url / model / api_key from the environment where they are empty.
void apply_llm_environment(LlmOptions& o);

class LlmError : public Error {
 public:
  explicit LlmError(const std::string& what) : Error(what) {}
};

struct ChatMessage {
  std::string role;  // "system" | "user" | "assistant"
  std::string content;
};

struct LlmReply {
  std::string content;
  bool cached = false;
  int attempts = 0;  // HTTP requests made (0 for a cache hit)
};

// The cache key of a request (exposed for tests and for the cache file name).
std::string llm_request_hash(const LlmOptions& o, const std::vector<ChatMessage>& messages);

class LlmClient {
 public:
  explicit LlmClient(LlmOptions options);  // UsageError for an empty or malformed URL
  ~LlmClient();
  LlmClient(LlmClient&&) noexcept;
  LlmClient& operator=(LlmClient&&) noexcept;

  const LlmOptions& options() const;
  LlmReply chat(const std::vector<ChatMessage>& messages) const;  // throws LlmError
  // One result per request, in order; a failed request gives error != "" instead of throwing.
  struct BatchResult {
    LlmReply reply;
    std::string error;
  };
  std::vector<BatchResult> chat_batch(const std::vector<std::vector<ChatMessage>>& requests) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::detect
