// The viewer's display: one triangle covering the viewport (no vertex buffer; an empty vertex
// array is bound). vUv runs over [0, 1]^2 with v = 0 at the top, matching the film's rows, which
// are uploaded top row first.
#version 330 core

out vec2 vUv;

void main() {
  vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID >> 1) * 4 - 1));
  vUv = vec2(0.5 * (p.x + 1.0), 0.5 * (1.0 - p.y));
  gl_Position = vec4(p, 0.0, 1.0);
}
