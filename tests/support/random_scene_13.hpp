#pragma once
/// \file random_scene_13.hpp
/// Seeded random scene TEXT of version 1.3 (docs/scene-format.md, "Version 1.3"): every
/// primitive kind (plane, box, cylinder and cone capped or open, disc, torus) placed with random
/// position, scale and rotation, and CSG objects (union, intersection, difference, nested) of
/// boxes, spheres, cylinders, cones and tori, under diffuse, mirror, checker and glass
/// (Fresnel, absorption) materials, with hard or filtered shadows. Test-only and gpurt-free
/// (the Rng and number printing of random_scene_12.hpp); coordinates are multiples of 1/64.
#include "random_scene_12.hpp"

#include <string>

namespace random13 {

using random12::q;
using random12::Rng;

struct Options {
    int width = 48;
    int height = 36;
};

inline std::string v3(double x, double y, double z) { return q(x) + ", " + q(y) + ", " + q(z); }

/// The random 1.3 scene of `seed`.
inline std::string random_scene_13(std::uint64_t seed, const Options& opt = {}) {
    Rng rng(seed);
    std::string s = "scene file version 1.3\n# random scene " + std::to_string(seed) + "\n";
    s += "<Camera>\nposition: " + v3(rng.uniform(-2, 2), rng.uniform(2, 4), rng.uniform(6, 8)) +
         "\nlook at: " + v3(rng.uniform(-0.5, 0.5), rng.uniform(0, 0.5), 0) +
         "\nup: 0, 1, 0\nfov: " + q(rng.uniform(35, 50)) + "\n<end>\n";
    s += "<Screen>\nwidth: " + std::to_string(opt.width) + "\nheight: " + std::to_string(opt.height) +
         "\ndepth: " + std::to_string(rng.int_in(2, 5)) +
         "\nbackground: " + v3(rng.uniform(0, 0.3), rng.uniform(0, 0.3), rng.uniform(0, 0.3)) +
         (rng.chance(0.5) ? "\nshadows: filtered" : "") + "\n<end>\n";
    s += "<Light>\nposition: " + v3(rng.uniform(-5, 5), rng.uniform(5, 9), rng.uniform(2, 6)) +
         "\ncolor: 0.875, 0.875, 0.875\n<next>\nposition: " +
         v3(rng.uniform(-6, -2), rng.uniform(3, 6), rng.uniform(-2, 4)) + "\ncolor: 0.375, 0.375, 0.4375\n<end>\n";
    // materials: 1 diffuse, 2 mirror, 3 checker floor, 4 glass (Fresnel, absorption), 5 clear glass
    s += "<Material>\nshininess: 20\nspecular: 0.375\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n";
    s += "<Material>\nshininess: 80\nspecular: 0.5\nreflection: 0.75\nrefraction: 1\ntransparency: 0\n<end>\n";
    s += "<Material>\nshininess: 10\nspecular: 0\nreflection: 0.125\nrefraction: 1\ntransparency: 0\nchecker: 0.25, "
         "0.25, 0.3125\nchecker size: 0.5\n<end>\n";
    s += "<Material>\nshininess: 100\nspecular: 0.75\nreflection: 0.0625\nrefraction: 1.5\ntransparency: 0.875\n"
         "fresnel: on\nabsorption: 0.25, 0.0625, 0.125\n<end>\n";
    s += "<Material>\nshininess: 100\nspecular: 0.75\nreflection: 0\nrefraction: 1.25\ntransparency: 0.75\n<end>\n";
    const auto color = [&] { return v3(rng.uniform(0.2, 1), rng.uniform(0.2, 1), rng.uniform(0.2, 1)); };
    const auto material = [&] { return std::to_string(rng.int_in(1, 5) == 3 ? 1 : rng.int_in(1, 5)); };
    const auto place = [&](double spread) {
        std::string p =
            "position: " + v3(rng.uniform(-spread, spread), rng.uniform(-0.5, 1), rng.uniform(-spread, spread)) + "\n";
        if (rng.chance(0.7))
            p += "rotation: " + v3(rng.uniform(-90, 90), rng.uniform(-90, 90), rng.uniform(-90, 90)) + "\n";
        if (rng.chance(0.4))
            p += "scale: " + v3(rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)) + "\n";
        return p;
    };
    s += "<Plane>\nnormal: " + v3(rng.uniform(-0.1, 0.1), 1, rng.uniform(-0.1, 0.1)) +
         "\npoint: 0, -1, 0\ncolor: 0.875, 0.875, 0.8125\nmaterial: 3\n<end>\n";
    // a primitive of kind k at `spread`, with extra lines (name) appended
    const auto primitive = [&](int k, double spread, bool closed, const std::string& extra) {
        std::string b;
        switch (k) {
            case 0:
                b = "<Box>\nmin: " + v3(-rng.uniform(0.2, 0.6), -rng.uniform(0.2, 0.6), -rng.uniform(0.2, 0.6)) +
                    "\nmax: " + v3(rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.6)) + "\n";
                break;
            case 1:
                b = "<Cylinder>\nradius: " + q(rng.uniform(0.15, 0.5)) + "\nheight: " + q(rng.uniform(0.3, 1.2)) +
                    "\ncapped: " + (closed || rng.chance(0.5) ? "on" : "off") + "\n";
                break;
            case 2:
                b = "<Cone>\nradius: " + q(rng.uniform(0.2, 0.6)) +
                    "\ntop radius: " + q(rng.chance(0.5) ? 0.0 : rng.uniform(0.05, 0.3)) +
                    "\nheight: " + q(rng.uniform(0.4, 1.2)) +
                    "\ncapped: " + (closed || rng.chance(0.5) ? "on" : "off") + "\n";
                break;
            case 3:
                b = "<Torus>\nmajor radius: " + q(rng.uniform(0.4, 0.7)) +
                    "\nminor radius: " + q(rng.uniform(0.08, 0.3)) + "\n";
                break;
            case 4:
                b = "<Sphere>\nposition: " +
                    v3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)) +
                    "\nradius: " + q(rng.uniform(0.2, 0.6)) + "\ncolor: " + color() + "\nmaterial: " + material() +
                    "\n" + extra + "<end>\n";
                return b;  // a sphere has no transform keys
            default:
                b = "<Disc>\nradius: " + q(rng.uniform(0.3, 0.7)) + "\ninner radius: " + q(rng.uniform(0, 0.25)) + "\n";
                break;
        }
        return b + place(spread) + "color: " + color() + "\nmaterial: " + material() + "\n" + extra + "<end>\n";
    };
    const int n = rng.int_in(4, 9);
    for (int i = 0; i < n; ++i) s += primitive(rng.int_in(0, 5) == 4 ? 5 : rng.int_in(0, 5), 2.5, false, "");
    // CSG objects: each operand placed near the object's centre
    const int m = rng.int_in(1, 3);
    for (int c = 0; c < m; ++c) {
        const std::string id = "c" + std::to_string(c) + "_";
        const double cx = rng.uniform(-2, 2), cz = rng.uniform(-2, 2);
        const int ops = rng.int_in(2, 4);
        std::string names;
        for (int i = 0; i < ops; ++i) {
            std::string p = primitive(rng.int_in(0, 4), 0.25, true, "name: " + id + std::to_string(i) + "\n");
            // shift the operand to the object's centre: rewrite its position line
            const std::size_t at = p.find("position: ");
            if (at != std::string::npos) {
                const std::size_t end = p.find('\n', at);
                p = p.substr(0, at) + "position: " +
                    v3(cx + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.6), cz + rng.uniform(-0.3, 0.3)) +
                    p.substr(end);
            }
            s += p;
            names += (i ? ", " : "") + id + std::to_string(i);
        }
        const char* kinds[3] = {"union", "intersection", "difference"};
        const char* op = kinds[rng.int_in(0, 2)];
        if (rng.chance(0.5)) {  // nested: (operands) op2 one more sphere
            s += "<CSG>\noperation: " + std::string(op) + "\noperands: " + names + "\nname: " + id + "in\n<end>\n";
            s += primitive(4, 0.25, true, "name: " + id + "x\n");
            s += "<CSG>\noperation: " + std::string(kinds[rng.int_in(0, 2)]) + "\noperands: " + id + "in, " + id +
                 "x\n<end>\n";
        } else {
            s += "<CSG>\noperation: " + std::string(op) + "\noperands: " + names + "\n<end>\n";
        }
    }
    // a few spheres and triangles: 1.3 keeps the old primitives in the same BVH
    s += "<Sphere>\nposition: " + v3(rng.uniform(-2, 2), 0, rng.uniform(-2, 2)) + "\nradius: 0.375\ncolor: " + color() +
         "\nmaterial: " + material() + "\n<end>\n";
    s += "<Triangle>\nvertices: -3, -1, -3; 3, -1, -3; 0, 2, -3.5\ncolor: " + color() + "\nmaterial: 1\n<end>\n";
    return s;
}

}  // namespace random13
