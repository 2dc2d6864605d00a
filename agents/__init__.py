"""agents: learners on sparse features (true online TD(lambda)), GVFs and a Horde."""
