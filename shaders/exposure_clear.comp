#version 460
// Zeroes the exposure histogram. Graph buffers are transient and start undefined, so the
// histogram pass accumulates into a buffer this pass has just written.
layout(local_size_x = 256) in;
layout(std430, binding = 0) writeonly buffer Histogram { uint bins[256]; } histogram;

void main() { histogram.bins[gl_LocalInvocationIndex] = 0u; }
