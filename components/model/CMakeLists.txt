# lola_model: the robot from config/robot (URDF via urdfdom + lola.yaml), kinematics with
# Eigen (poses, Jacobians, CoM), Model/Data split, no allocation per tick. No DDS.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)

add_library(lola_model
  src/kinematics.cpp
  src/model.cpp
  src/robot_description.cpp
  src/urdf_loader.cpp)
target_include_directories(lola_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_model
  PUBLIC Eigen3::Eigen lola_config
  PRIVATE urdfdom::urdfdom_model)
lola_target_warnings(lola_model)

# lola_model CLI: model summary, frame poses and CoM as text or JSON.
add_executable(lola_model_cli src/lola_model_main.cpp)
set_target_properties(lola_model_cli PROPERTIES OUTPUT_NAME lola_model)
target_link_libraries(lola_model_cli PRIVATE lola_model)
target_compile_definitions(lola_model_cli PRIVATE
  LOLA_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/config/robot/lola.urdf"
  LOLA_DEFAULT_ROBOT="${PROJECT_SOURCE_DIR}/config/robot/lola.yaml")
lola_target_warnings(lola_model_cli)
