#pragma once
/// \file shapes/cylinder.hpp
/// Finite cylinder about the y axis of its frame, from y = 0 to y = height, capped by default
/// (format 1.3 `<Cylinder>`): the frustum of shapes/cone.hpp with equal radii.
#include "gpurt/shapes/cone.hpp"

namespace gpurt {

struct CylinderShape : FrustumShape {
    static constexpr const char* tag = "<Cylinder>";
    static constexpr const char* noun = "cylinder";
    static constexpr int key_count = 3;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"radius", ShapeKeyKind::number, 0, false, 0.0f, ShapeKeyCheck::positive},
        {"height", ShapeKeyKind::number, 2, false, 0.0f, ShapeKeyCheck::positive},
        {"capped", ShapeKeyKind::on_off, 0, true, 1.0f, ShapeKeyCheck::none},
    };
    static const char* make(const ShapeDesc& d, Shape& s) {
        s.param[0] = Vec4(d.n[0], d.n[0], d.n[2], 0.0f);
        if (d.on_off & 1u) s.flags |= k_shape_capped;
        return nullptr;
    }
};

}  // namespace gpurt
