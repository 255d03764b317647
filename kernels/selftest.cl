// Runtime self-test: proves embedded kernels build and run on the selected device.
__kernel void selftest_iota(__global int* out) {
  const int i = get_global_id(0);
  out[i] = i * i;
}
