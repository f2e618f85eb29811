#version 460
// Deliberately broken: an undeclared identifier. The shader build must fail on it.
layout(local_size_x = 64) in;
void main() { undeclared_value = 1u; }
