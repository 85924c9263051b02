#version 460
// How an engine uses the AO: ambient light times accessibility plus one directional light.
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform sampler2D accessibility;
layout(set = 0, binding = 1) uniform sampler2D eye_normal;
layout(push_constant) uniform Light { vec4 direction; vec4 ambient; vec4 sun; } light;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(eye_normal, p, 0);
    if (n.w == 0.0) {
        color = vec4(0.55, 0.65, 0.8, 1.0); // sky
        return;
    }
    float a = texelFetch(accessibility, p, 0).r;
    float diffuse = max(0.0, dot(normalize(n.xyz), -light.direction.xyz));
    vec3 c = light.ambient.rgb * a + light.sun.rgb * diffuse;
    color = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}
