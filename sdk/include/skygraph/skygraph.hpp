// The one include for plugin authors.
//
//   #include <skygraph/skygraph.hpp>
//   namespace sg = skygraph;
//   class MyNode : public sg::Node { ... };   // see node.hpp
//   SKYGRAPH_PLUGIN(MyNode)                    // see plugin.hpp
#pragma once

#include "skygraph/angles.hpp"
#include "skygraph/camera.hpp"
#include "skygraph/csv.hpp"
#include "skygraph/node.hpp"
#include "skygraph/output_file.hpp"
#include "skygraph/packet.hpp"
#include "skygraph/packets.hpp"
#include "skygraph/pixel_aspect.hpp"
#include "skygraph/plugin.hpp"
#include "skygraph/spec.hpp"
