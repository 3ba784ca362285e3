// The annotation of member functions of data types that host code and kernels share (EnergyLedger's).
// Their bodies are the same in every translation unit, so only the annotation differs between those
// nvcc/hipcc compile and the others, as with Eigen's EIGEN_DEVICE_FUNC; formulas whose bodies differ by
// flavour use DUSTAGG_HD and the flavour namespaces of portability.hpp instead.
#pragma once

#if defined(__CUDACC__) || defined(__HIPCC__)
#define DUSTAGG_SHARED_HD __host__ __device__ inline
#else
#define DUSTAGG_SHARED_HD inline
#endif
