#include "lola/bus/qos_check.hpp"

#include <tinyxml2.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutConsumer.hpp>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "lola/bus/participant.hpp"
#include "lola/bus/topics.hpp"

namespace lola::bus {
namespace {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::dds::Log;
using eprosima::fastrtps::types::ReturnCode_t;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

// Fast DDS reads <dds><profiles> or a bare <profiles>.
const XMLElement* profiles_of(const XMLDocument& document) {
  const XMLElement* root = document.RootElement();
  if (!root) return nullptr;
  if (std::string(root->Name()) == "profiles") return root;
  return root->FirstChildElement("profiles");
}

std::string kind_of(const XMLElement& profile) {
  const std::string name = profile.Name();
  if (name == "publisher") return "data_writer";  // Fast DDS's older names, same profiles
  if (name == "subscriber") return "data_reader";
  return name;
}

std::string label_of(const XMLElement& profile) {
  const char* name = profile.Attribute("profile_name");
  return kind_of(profile) + (name ? " '" + std::string(name) + "'" : std::string());
}

void load_document(const std::string& path, XMLDocument& document) {
  if (document.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    const int line = document.ErrorLineNum();
    throw BusError(path + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                   ": malformed XML: " + document.ErrorStr());
  }
}

// Loads one profile (and the transport descriptors it may refer to) into Fast DDS under names
// no real profile has: true if Fast DDS accepts it.
bool fast_dds_accepts(const XMLElement& profile, const XMLElement* transports, int trial) {
  XMLDocument document;
  XMLElement* dds = document.NewElement("dds");
  document.InsertEndChild(dds);
  XMLElement* profiles = document.NewElement("profiles");
  dds->InsertEndChild(profiles);
  if (transports) profiles->InsertEndChild(transports->DeepClone(&document));
  XMLNode* copy = profiles->InsertEndChild(profile.DeepClone(&document));
  const std::string suffix = ".lola_check_" + std::to_string(trial);
  if (const char* name = copy->ToElement()->Attribute("profile_name"))
    copy->ToElement()->SetAttribute("profile_name", (name + suffix).c_str());
  copy->ToElement()->DeleteAttribute("is_default_profile");
  // transport ids are global too: rename every use alike
  std::vector<XMLElement*> pending{dds};
  while (!pending.empty()) {
    XMLElement* element = pending.back();
    pending.pop_back();
    if (std::string(element->Name()) == "transport_id" && element->GetText())
      element->SetText((std::string(element->GetText()) + suffix).c_str());
    for (XMLElement* child = element->FirstChildElement(); child;
         child = child->NextSiblingElement())
      pending.push_back(child);
  }
  tinyxml2::XMLPrinter printer;
  document.Print(&printer);
  return DomainParticipantFactory::get_instance()->load_XML_profiles_string(
             printer.CStr(), static_cast<size_t>(printer.CStrSize() - 1)) ==
         ReturnCode_t::RETCODE_OK;
}

// The element of `profile` whose removal makes Fast DDS accept it, as deep as possible (the
// names from the profile down to it in `chain`); null if no single element does.
const XMLElement* rejected_element(const XMLElement& profile, const XMLElement* transports,
                                   int& trial, std::vector<std::string>& chain) {
  std::vector<int> indices;  // child indices from the profile down to the current element
  const XMLElement* current = &profile;
  const XMLElement* culprit = nullptr;
  while (current) {
    const XMLElement* next = nullptr;
    int index = 0;
    for (const XMLElement* child = current->FirstChildElement(); child;
         child = child->NextSiblingElement(), ++index) {
      XMLDocument scratch;
      XMLElement* copy = profile.DeepClone(&scratch)->ToElement();
      scratch.InsertEndChild(copy);
      XMLElement* parent = copy;
      for (int step : indices) {
        parent = parent->FirstChildElement();
        for (int i = 0; i < step; ++i)
          parent = parent->NextSiblingElement();
      }
      XMLElement* removed = parent->FirstChildElement();
      for (int i = 0; i < index; ++i)
        removed = removed->NextSiblingElement();
      parent->DeleteChild(removed);
      if (fast_dds_accepts(*copy, transports, ++trial)) {
        next = child;
        indices.push_back(index);
        chain.emplace_back(child->Name());
        break;
      }
    }
    if (next) culprit = next;
    current = next;
  }
  return culprit;
}

}  // namespace

void check_qos_profile_file(const std::string& path) {
  XMLDocument document;
  load_document(path, document);
  const XMLElement* profiles = profiles_of(document);
  if (!profiles)
    throw BusError(
        path + ":" +
        std::to_string(document.RootElement() ? document.RootElement()->GetLineNum() : 1) +
        ": dds.profiles: no <profiles> element");
  std::set<std::pair<std::string, std::string>> present;
  for (const XMLElement* profile = profiles->FirstChildElement(); profile;
       profile = profile->NextSiblingElement()) {
    if (const char* name = profile->Attribute("profile_name"))
      present.emplace(kind_of(*profile), name);
  }
  // Every profile a topic of topics.hpp or a node asks for by name.
  std::vector<std::pair<std::string, std::string>> required{
      {"participant", profiles::kParticipant},
      {"participant", profiles::kParticipantShm},
      {"data_reader", profiles::kStreamLatest},
      {"data_writer", profiles::kBestEffort},
      {"data_reader", profiles::kBestEffort}};
  for (const TopicSpec& topic :
       {topics::kDeviceState, topics::kDeviceCommand, topics::kJointCommand, topics::kSensors,
        topics::kEstimate, topics::kPlan, topics::kModification, topics::kStabilizer,
        topics::kUserCommand, topics::kPush, topics::kSimControl, topics::kTruth, topics::kHealth,
        topics::kProbePing, topics::kProbePong}) {
    required.emplace_back("data_writer", topic.writer_profile);
    required.emplace_back("data_reader", topic.reader_profile);
  }
  for (const auto& [kind, name] : required) {
    if (!present.count({kind, name}))
      throw BusError(path + ":" + std::to_string(profiles->GetLineNum()) + ": profiles: no " +
                     kind + " profile '" + name + "' (the bus's topics need it)");
  }
}

std::string locate_qos_rejection(const std::string& path) {
  XMLDocument document;
  try {
    load_document(path, document);
  } catch (const BusError& error) {
    return error.what();
  }
  const XMLElement* profiles = profiles_of(document);
  if (!profiles) return {};
  const XMLElement* transports = profiles->FirstChildElement("transport_descriptors");
  // Fast DDS logs every rejection; the trials' would bury the one that matters.
  Log::Flush();
  Log::ClearConsumers();
  std::string found;
  int trial = 0;
  for (const XMLElement* profile = profiles->FirstChildElement(); profile && found.empty();
       profile = profile->NextSiblingElement()) {
    if (profile == transports || fast_dds_accepts(*profile, transports, ++trial)) continue;
    std::vector<std::string> chain;
    const XMLElement* culprit = rejected_element(*profile, transports, trial, chain);
    const XMLElement* where = culprit ? culprit : profile;
    std::string key = label_of(*profile);
    for (const std::string& name : chain)
      key += " > " + name;
    const char* text = culprit ? culprit->GetText() : nullptr;
    found = path + ":" + std::to_string(where->GetLineNum()) + ": " + key +
            (culprit ? ": Fast DDS rejects this element" : ": Fast DDS rejects this profile") +
            (text ? " ('" + std::string(text) + "')" : std::string());
  }
  Log::RegisterConsumer(std::make_unique<eprosima::fastdds::dds::StdoutConsumer>());
  return found;
}

}  // namespace lola::bus
