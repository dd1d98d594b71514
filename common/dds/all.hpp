#pragma once
/// Everything a service needs from the DDS layer.
#include "dds/env.hpp"
#include "dds/error.hpp"
#include "dds/message_util.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/topic_traits.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
