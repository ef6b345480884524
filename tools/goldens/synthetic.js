// Deterministic synthetic test images, shared by the golden page and the C++ tests
// (tests/vision/tflite_test_inputs.hpp implements the same formulas). Integer arithmetic only,
// so JavaScript and C++ produce bit-identical float32 inputs. S = image side, x = column,
// y = row, c = channel (R, G, B); NHWC layout, batch 1; "/" below is integer division.
//
// "figure": a stick figure on a gradient (well-conditioned: float32 rounding stays small)
//   v  = 64 + x(40 + 30c)/S + y(90 - 20c)/S                        background
//   head  (x - S/2)^2 + (y - 3S/10)^2 < (S/12)^2          → 220 - 40c
//   torso |x - S/2| < S/7,  4S/10 <= y < 7S/10             → 40 + 50c
//   legs  7S/10 <= y < 19S/20, |x - S/2 ± S/14| < S/20     → 30 + 20c
//   arms  4S/10 <= y < 6S/10, S/7 <= |x - S/2| < S/7 + S/12 → 180 - 30c
//   u8 = v + (7x + 13y) mod 5                                       (later rules win)
// "rings": rings plus a fine XOR texture (a hard, high-frequency input)
//   u8 = (a(c + 1) + 3b + xc) & 255,  a = ((x - S/2)^2 + (y - S/3)^2) >> 6,  b = (x XOR y) & 31
// landmark range [0, 1]:  u8 / 255;  detector range [-1, 1]: u8 / 127.5 - 1
const idiv = (a, b) => Math.floor(a / b);  // all operands here are non-negative

export function figureU8(S, x, y, c) {
  let v = 64 + idiv(x * (40 + 30 * c), S) + idiv(y * (90 - 20 * c), S);
  const dx = x - idiv(S, 2), adx = Math.abs(dx);
  const hy = y - idiv(S * 3, 10), hr = idiv(S, 12);
  if (dx * dx + hy * hy < hr * hr) v = 220 - 40 * c;
  if (adx < idiv(S, 7) && y >= idiv(S * 4, 10) && y < idiv(S * 7, 10)) v = 40 + 50 * c;
  if (y >= idiv(S * 7, 10) && y < idiv(S * 19, 20) &&
      (Math.abs(dx + idiv(S, 14)) < idiv(S, 20) || Math.abs(dx - idiv(S, 14)) < idiv(S, 20)))
    v = 30 + 20 * c;
  if (y >= idiv(S * 4, 10) && y < idiv(S * 6, 10) && adx >= idiv(S, 7) && adx < idiv(S, 7) + idiv(S, 12))
    v = 180 - 30 * c;
  return v + (7 * x + 13 * y) % 5;
}

export function ringsU8(S, x, y, c) {
  const dx = x - (S >> 1), dy = y - idiv(S, 3);
  const a = (dx * dx + dy * dy) >> 6;
  const b = (x ^ y) & 31;
  return (a * (c + 1) + 3 * b + x * c) & 255;
}

export function syntheticImage(pattern, size, range) {
  const f = pattern === 'rings' ? ringsU8 : figureU8;
  const out = new Float32Array(size * size * 3);
  let i = 0;
  for (let y = 0; y < size; ++y)
    for (let x = 0; x < size; ++x)
      for (let c = 0; c < 3; ++c) {
        const u = f(size, x, y, c);
        out[i++] = range === 'signed' ? u / 127.5 - 1 : u / 255;
      }
  return out;
}
