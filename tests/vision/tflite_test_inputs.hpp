#pragma once
// The deterministic synthetic images that the TFLite goldens were computed on, the same integer
// formulas as tools/goldens/synthetic.js (documented there), so the inputs need not be stored.
// Used by tests/vision/test_tflite_golden.cpp and bench/tflite.cpp.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "oad2d/core/array.hpp"

namespace oad2d::test {

inline int figure_u8(int S, int x, int y, int c) {
  int v = 64 + x * (40 + 30 * c) / S + y * (90 - 20 * c) / S;
  const int dx = x - S / 2, adx = std::abs(dx);
  const int hy = y - S * 3 / 10, hr = S / 12;
  if (dx * dx + hy * hy < hr * hr) v = 220 - 40 * c;
  if (adx < S / 7 && y >= S * 4 / 10 && y < S * 7 / 10) v = 40 + 50 * c;
  if (y >= S * 7 / 10 && y < S * 19 / 20 && (std::abs(dx + S / 14) < S / 20 || std::abs(dx - S / 14) < S / 20))
    v = 30 + 20 * c;
  if (y >= S * 4 / 10 && y < S * 6 / 10 && adx >= S / 7 && adx < S / 7 + S / 12) v = 180 - 30 * c;
  return v + (7 * x + 13 * y) % 5;
}

inline int rings_u8(int S, int x, int y, int c) {
  const int dx = x - (S >> 1), dy = y - S / 3;
  const int a = (dx * dx + dy * dy) >> 6;
  const int b = (x ^ y) & 31;
  return (a * (c + 1) + 3 * b + x * c) & 255;
}

// (1, S, S, 3) float32; pattern "figure" or "rings"; signed → u8/127.5 − 1, else u8/255.
// JavaScript divides in double and rounds to float32 when storing; so do we.
inline Array synthetic_image(const std::string& pattern, int S, bool signed_range) {
  Array a(DType::Float32, {1, S, S, 3});
  float* p = a.data<float>();
  for (int y = 0; y < S; ++y)
    for (int x = 0; x < S; ++x)
      for (int c = 0; c < 3; ++c) {
        const int u = pattern == "rings" ? rings_u8(S, x, y, c) : figure_u8(S, x, y, c);
        *p++ = static_cast<float>(signed_range ? u / 127.5 - 1.0 : u / 255.0);
      }
  return a;
}

}  // namespace oad2d::test
