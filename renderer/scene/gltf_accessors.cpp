// The glTF loader's buffers and accessors (gltf_reader.h lists its files): a buffer view's
// bytes checked against its buffer, and an accessor's elements read as doubles the way the spec
// converts them (normalized integers to [0, 1] or [-1, 1]), through its view's stride and its
// sparse substitutions. Every count, offset and stride is checked against what the file holds
// before anything is allocated.
#include <algorithm>
#include <cstring>

#include "scene/gltf_reader.h"

namespace paprsek::gltf_detail {

namespace {

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}
const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "an unknown type";
  }
}
/// Bytes of one component of the types the spec allows (INT and DOUBLE are not among them).
int componentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

/// One component at `p`, as the spec converts it: normalized integers to [0, 1] or [-1, 1]
/// (signed: max(c / (2^(n-1) - 1), -1)), other integers as they are.
double component(const uint8_t* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}


}  // namespace

std::pair<const uint8_t*, size_t> GltfReader::viewBytes(int view,
                                                        const std::string& usePath) const {
  checkIndex(view, g_.bufferViews, usePath + " bufferView", "bufferViews");
  const tinygltf::BufferView& bv = g_.bufferViews[size_t(view)];
  const std::string vp = idx("bufferViews", size_t(view));
  checkIndex(bv.buffer, g_.buffers, key(vp, "buffer"), "buffers");
  const tinygltf::Buffer& b = g_.buffers[size_t(bv.buffer)];
  if (bv.byteOffset > b.data.size() || bv.byteLength > b.data.size() - bv.byteOffset)
    fail(vp, "bytes " + std::to_string(bv.byteOffset) + " to " +
                 std::to_string(uint64_t(bv.byteOffset) + bv.byteLength) + " lie beyond the " +
                 std::to_string(b.data.size()) + " bytes of buffers[" +
                 std::to_string(bv.buffer) + "]");
  return {b.data.data() + bv.byteOffset, bv.byteLength};
}

Elements GltfReader::readAccessor(int index, const std::string& usePath,
                                  std::initializer_list<int> types) {
  checkIndex(index, g_.accessors, usePath, "accessors");
  const tinygltf::Accessor& a = g_.accessors[size_t(index)];
  const std::string ap = idx("accessors", size_t(index));
  const std::string use = "(used as " + usePath + ") ";
  const auto failA = [&](const std::string& field, const std::string& problem) {
    fail(field, use + problem);
  };
  bool typeOk = false;
  std::string allowed;
  for (int t : types) {
    typeOk = typeOk || a.type == t;
    (allowed += allowed.empty() ? "" : " or ") += typeName(t);
  }
  if (!typeOk) failA(key(ap, "type"), std::string(typeName(a.type)) + " where " + allowed +
                                         " is needed");
  const int cb = componentBytes(a.componentType);
  if (cb == 0)
    failA(key(ap, "componentType"),
          std::to_string(a.componentType) + " is not a component type glTF allows");
  if (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    failA(key(ap, "normalized"), "is only allowed for byte and short components");
  Elements e;
  e.comps = componentCount(a.type);
  const size_t elemBytes = size_t(cb) * size_t(e.comps);
  if (a.count < 1) failA(key(ap, "count"), "must be at least 1");
  if (a.count > kMaxCount)
    failA(key(ap, "count"), std::to_string(a.count) + " is more than 2^31 elements");
  e.count = a.count;
  const uint8_t* data = nullptr;
  size_t stride = elemBytes;
  if (a.bufferView >= 0) {
    const auto [bytes, size] = viewBytes(a.bufferView, key(ap, "bufferView"));
    const tinygltf::BufferView& bv = g_.bufferViews[size_t(a.bufferView)];
    if (bv.byteStride != 0) {
      if (bv.byteStride < elemBytes || bv.byteStride > 252)
        fail(key(idx("bufferViews", size_t(a.bufferView)), "byteStride"),
             use + std::to_string(bv.byteStride) + " is not in [" + std::to_string(elemBytes) +
                 ", 252] for " + ap + "'s elements of " + std::to_string(elemBytes) + " bytes");
      stride = bv.byteStride;
    }
    const uint64_t need = uint64_t(stride) * (a.count - 1) + elemBytes;
    if (a.byteOffset > size || need > size - a.byteOffset)
      failA(ap, std::to_string(a.count) + " elements of " + std::to_string(elemBytes) +
                    " bytes (stride " + std::to_string(stride) + ") from offset " +
                    std::to_string(a.byteOffset) + " need " +
                    std::to_string(uint64_t(std::min<size_t>(a.byteOffset, kMaxFileBytes * 4)) +
                                   need) +
                    " bytes, but bufferViews[" + std::to_string(a.bufferView) + "] holds " +
                    std::to_string(size));
    data = bytes + a.byteOffset;
  } else if (a.count > maxZeroElements_) {
    failA(key(ap, "count"), std::to_string(a.count) +
                                " elements without a bufferView: more than the file's size "
                                "allows (" +
                                std::to_string(maxZeroElements_) + ")");
  }
  // Sparse substitution: checked fully before anything is allocated.
  const uint8_t* sparseIdx = nullptr;
  const uint8_t* sparseVal = nullptr;
  size_t sparseCount = 0;
  int sparseType = 0;
  if (a.sparse.isSparse) {
    const std::string sp = key(ap, "sparse");
    if (a.sparse.count < 1 || uint64_t(a.sparse.count) > a.count)
      failA(key(sp, "count"), std::to_string(a.sparse.count) + " is not in [1, " +
                                  std::to_string(a.count) + "]");
    sparseCount = size_t(a.sparse.count);
    sparseType = a.sparse.indices.componentType;
    const int ib = componentBytes(sparseType);
    if (ib == 0 || sparseType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        sparseType == TINYGLTF_COMPONENT_TYPE_BYTE || sparseType == TINYGLTF_COMPONENT_TYPE_SHORT)
      failA(key(sp, "indices.componentType"),
            std::to_string(sparseType) + " is not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    const auto region = [&](int view, int offset, size_t bytesEach, const std::string& p) {
      const auto [bytes, size] = viewBytes(view, key(p, "bufferView"));
      const uint64_t need = uint64_t(bytesEach) * sparseCount;
      if (offset < 0 || size_t(offset) > size || need > size - size_t(offset))
        failA(p, std::to_string(sparseCount) + " elements of " + std::to_string(bytesEach) +
                     " bytes from offset " + std::to_string(offset) + " lie beyond bufferViews[" +
                     std::to_string(view) + "] (" + std::to_string(size) + " bytes)");
      return bytes + offset;
    };
    sparseIdx = region(a.sparse.indices.bufferView, a.sparse.indices.byteOffset, size_t(ib),
                       key(sp, "indices"));
    sparseVal = region(a.sparse.values.bufferView, a.sparse.values.byteOffset, elemBytes,
                       key(sp, "values"));
  }
  e.v.assign(e.count * size_t(e.comps), 0.0);
  if (data)
    for (size_t i = 0; i < e.count; ++i)
      for (int c = 0; c < e.comps; ++c)
        e.v[i * e.comps + c] =
            component(data + i * stride + size_t(c) * cb, a.componentType, a.normalized);
  for (size_t s = 0; s < sparseCount; ++s) {
    const double target = component(sparseIdx + s * componentBytes(sparseType), sparseType, false);
    if (!(target < double(e.count)))
      failA(key(ap, "sparse.indices"), "index " + std::to_string(uint64_t(target)) +
                                           " (entry " + std::to_string(s) +
                                           ") is not below the count " + std::to_string(e.count));
    for (int c = 0; c < e.comps; ++c)
      e.v[size_t(target) * e.comps + c] =
          component(sparseVal + s * elemBytes + size_t(c) * cb, a.componentType, a.normalized);
  }
  return e;
}

void GltfReader::checkFinite(const Elements& e, int accessor, const std::string& usePath,
                             double limit) const {
  for (size_t i = 0; i < e.v.size(); ++i) {
    if (!std::isfinite(e.v[i]))
      fail(usePath, "accessors[" + std::to_string(accessor) + "] element " +
                        std::to_string(i / e.comps) + " is not finite (NaN or Inf)");
    if (std::abs(e.v[i]) > limit)
      fail(usePath, "accessors[" + std::to_string(accessor) + "] element " +
                        std::to_string(i / e.comps) +
                        " is too large: coordinates must be within +-1e18");
  }
}

}  // namespace paprsek::gltf_detail
